// Stage 6 (exact, compute): a candidate is an edge when its component holds a strong pixel. For
// each edge pixel this pass also does stage 7 (eq. 8, the refined point; written out only with
// WRITE_SUBPIXEL) and stage 8's outline rule (the block holding the refined point is an outline
// block), as scatters: their cost follows the edge count, not the screen.
layout(local_size_x = 64) in;
#include "common/candidates.glsl"
#include "common/subpixel.glsl"
layout(r8, binding = 0) writeonly uniform image2D u_edges;
#ifdef OUTLINE
layout(r8, binding = 1) writeonly uniform image2D u_outline;
uniform int u_P;
uniform ivec2 u_blocks;
uniform ivec2 u_tile;         // the atlas tile (0: a frame of its own; refined_block)
#endif
#ifdef WRITE_SUBPIXEL
layout(rg32f, binding = 2) writeonly uniform image2D u_subpixel;
#endif
uniform sampler2D u_grad;
uniform sampler2D u_magnitude;
uniform ivec2 u_size;
void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= counts[0]) return;
    if (S[L[k]] == 0u) return;
    uint pix = cand[k] & ~STRONG_BIT;
    ivec2 p = ivec2(int(pix) % u_size.x, int(pix) / u_size.x);
    imageStore(u_edges, p, vec4(1.0));
    atomicAdd(counts[1], 1u);
#if defined(OUTLINE) || defined(WRITE_SUBPIXEL)
    // eq. (8): the parabola along the dominant axis, centred on the peak
    vec2 g = texelFetch(u_grad, p, 0).rg;
    ivec2 axis = abs(g.x) >= abs(g.y) ? ivec2(1, 0) : ivec2(0, 1);
    float m[5];
    for (int i = 0; i < 5; ++i)
        m[i] = texelFetch(u_magnitude, clamp(p + (i - 2) * axis, ivec2(0), u_size - 1), 0).r;
    float t = subpixel_offset(m[0], m[1], m[2], m[3], m[4]);
#ifdef NO_SUBPIXEL
    t = 0.0;
#endif
    vec2 d = vec2(axis) * t;
#endif
#ifdef WRITE_SUBPIXEL
    imageStore(u_subpixel, p, vec4(d, 0.0, 0.0));
#endif
#ifdef OUTLINE
    ivec2 blk = clamp(refined_block(p, d, u_P, u_tile), ivec2(0), u_blocks - 1);
    imageStore(u_outline, blk, vec4(1.0));
#endif
}
