// Stage 8, outlines, one fragment per block (the compute path scatters them in
// hysteresis_output.comp instead). PIXEL_P = PixelSize, compile-time: the window loops unroll.
// CODES (image edges, GL 3.3 path): u_src holds subpixel.frag's codes: a block is an outline block
// if a pixel's code points to it (the block holding its refined point). |offset| <= 1.5 px, so only
// the pixels from two left of / above the block to one right of / below it can; the window
// [bP - 2, bP + P + 1] covers them.
// Otherwise (geometry edges, offsets 0): u_src is an edge map; a block is an outline block if one
// of its own pixels is an edge.
// Pixels are read through common/window.glsl (textureGather: four per fetch on GLSL >= 400);
// window texels outside the image repeat the border pixel, which is harmless: each is tested at
// its clamped (real) position.
#ifdef CODES
#define WIN_R ((PIXEL_P + 3) / 2)
#define WIN_START (-2)
#else
#define WIN_R ((PIXEL_P - 1) / 2)
#define WIN_START 0
#endif
#include "common/window.glsl"
uniform sampler2D u_src;
uniform ivec2 u_blocks;
out vec4 o_outline;
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_src, 0);
    ivec2 start = b * PIXEL_P + WIN_START;        // the window's top-left pixel
    load_window(u_src, start + WIN_R);
    bool hit = false;
    for (int j = -WIN_R; j <= WIN_R + 1; ++j)
        for (int i = -WIN_R; i <= WIN_R + 1; ++i) {
            ivec2 q = clamp(start + WIN_R + ivec2(i, j), ivec2(0), size - 1);
            float v = WIN(i, j);
#ifdef CODES
            int code = int(v * 255.0 + 0.5) - 1;
            ivec2 off = ivec2(code % 5, code / 5) - 2;
            hit = hit || (code >= 0 && q / PIXEL_P + off == b);
#else
            hit = hit || (v > 0.5 && q / PIXEL_P == b);
#endif
        }
    o_outline = vec4(hit ? 1.0 : 0.0);
}
