// Stage 7: sub-pixel refinement, eq. (8) (common/subpixel.glsl), for the edge pixels of the GL 3.3
// path (the compute path does it in hysteresis_output.comp). Replicate border. Drawn with the
// candidate mask (only candidates run; the targets are cleared to 0 first).
// With OUTLINE_CODE it also writes, for stage 8's outline rule, where the refined point of an edge
// pixel lands: code = 1 + (ox + 2) + 5 (oy + 2), (ox, oy) = the outline block minus the pixel's
// own block (-1..2 at PixelSize 1, -1..1 above), 0 = not an edge. The outline pass then reads
// one 8-bit window per block instead of the edges and the offsets.
#include "common/subpixel.glsl"
uniform sampler2D u_edges;      // image (Canny) edges only: geometry edges keep offset 0
uniform sampler2D u_grad;
uniform sampler2D u_magnitude;
layout(location = 0) out vec4 o_offset;
#ifdef OUTLINE_CODE
uniform ivec2 u_blocks;
uniform ivec2 u_tile;          // the atlas tile (0: a frame of its own; refined_block)
layout(location = 1) out vec4 o_code;
#endif
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_magnitude, 0);
    vec2 g = texelFetch(u_grad, p, 0).rg;
    ivec2 axis = abs(g.x) >= abs(g.y) ? ivec2(1, 0) : ivec2(0, 1);
    float m[5];
    for (int k = 0; k < 5; ++k)
        m[k] = texelFetch(u_magnitude, clamp(p + (k - 2) * axis, ivec2(0), size - 1), 0).r;
    float t = subpixel_offset(m[0], m[1], m[2], m[3], m[4]);
    bool edge = texelFetch(u_edges, p, 0).r > 0.5;
#ifdef DISABLED
    t = 0.0;    // edge.subpixel off: every offset is 0
#endif
    vec2 d = edge ? vec2(axis) * t : vec2(0.0);
    o_offset = vec4(d, 0.0, 0.0);
#ifdef OUTLINE_CODE
    ivec2 blk = clamp(refined_block(p, d, PIXEL_P, u_tile), ivec2(0), u_blocks - 1);
    ivec2 off = blk - p / PIXEL_P;
    o_code = vec4(edge ? float(1 + (off.x + 2) + 5 * (off.y + 2)) / 255.0 : 0.0);
#endif
}
