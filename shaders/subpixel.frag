// Stage 7: sub-pixel refinement, eq. (8) (common/subpixel.glsl), for the edge pixels of the GL 3.3
// path (the compute path does it in hysteresis_output.comp). Replicate border.
#include "common/subpixel.glsl"
uniform sampler2D u_edges;      // image (Canny) edges only: geometry edges keep offset 0
uniform sampler2D u_grad;
uniform sampler2D u_magnitude;
out vec4 o_offset;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_magnitude, 0);
    vec2 g = texelFetch(u_grad, p, 0).rg;
    ivec2 axis = abs(g.x) >= abs(g.y) ? ivec2(1, 0) : ivec2(0, 1);
    float m[5];
    for (int k = 0; k < 5; ++k)
        m[k] = texelFetch(u_magnitude, clamp(p + (k - 2) * axis, ivec2(0), size - 1), 0).r;
    float t = subpixel_offset(m[0], m[1], m[2], m[3], m[4]);
    float on = texelFetch(u_edges, p, 0).r > 0.5 ? 1.0 : 0.0;
#ifdef DISABLED
    on = 0.0;   // edge.subpixel off: every offset is 0
#endif
    o_offset = vec4(on * vec2(axis) * t, 0.0, 0.0);
}
