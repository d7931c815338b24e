// Stage 3: Gaussian blur, eq. (6)/(7), one 2-D pass over a (2R+1)^2 window. The weights are eq. (7)
// sampled at integer offsets and normalised (computed in float64 on the CPU; the 2-D kernel is the
// outer product of the 1-D one). With ROUND8 (edge.canny_8bit) the result is rounded to 8-bit
// codes, OpenCV's Canny input. BLUR_R = kernel radius (compile-time: llvmpipe unrolls it).
#define WIN_R BLUR_R
#include "common/window.glsl"
uniform sampler2D u_src;
uniform float u_weight[BLUR_R + 1];
out vec4 o_value;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    load_window(u_src, p);
    float s = 0.0;
    for (int j = -BLUR_R; j <= BLUR_R; ++j) {
        float row = 0.0;
        for (int i = -BLUR_R; i <= BLUR_R; ++i)
            row += u_weight[i < 0 ? -i : i] * WIN(i, j);
        s += u_weight[j < 0 ? -j : j] * row;
    }
#ifdef ROUND8
    s = clamp(floor(s + 0.5), 0.0, 255.0);
#endif
    o_value = vec4(s, 0.0, 0.0, 0.0);
}
