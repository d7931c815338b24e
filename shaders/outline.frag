// Stage 8, outlines: a block is an outline block if it holds the refined point (x + dx, y + dy) of
// an edge pixel: floor((x + dx + 0.5) / P) = bx (clamped to the grid). |dx| <= 1.5, so only the
// block's pixels, two pixels above and left of it and one below and right can land in it.
#include "common/blocks.glsl"
uniform sampler2D u_edges;
#ifdef HAS_SUBPIXEL
uniform sampler2D u_subpixel;
#endif
uniform ivec2 u_blocks;
out vec4 o_outline;
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 o = max(block_origin(b) - 2, ivec2(0)), e = min(block_end(b) + 1, u_full_size);
    bool hit = false;
    for (int y = o.y; y < e.y && !hit; ++y)
        for (int x = o.x; x < e.x; ++x) {
            ivec2 p = ivec2(x, y);
            if (texelFetch(u_edges, p, 0).r > 0.5) {
#ifdef HAS_SUBPIXEL
                vec2 d = texelFetch(u_subpixel, p, 0).rg;
#else
                vec2 d = vec2(0.0);
#endif
                ivec2 t = clamp(ivec2(floor((vec2(p) + d + 0.5) / float(u_P))), ivec2(0), u_blocks - 1);
                if (t == b) { hit = true; break; }
            }
        }
    o_outline = vec4(hit ? 1.0 : 0.0);
}
