// Stage 7: sub-pixel refinement, eq. (8) with n = 2: the Lagrange parabola through the magnitude
// at -1, 0, +1 along the dominant axis of the gradient peaks at t = 0.5 (a - c) / (a - 2b + c).
// Guards: no peak or a zero denominator -> t = 0; t is clamped to [-0.5, 0.5]. Replicate border.
#define WIN_R 1
#include "common/window.glsl"
uniform sampler2D u_edges;      // image (Canny) edges only: geometry edges keep offset 0
uniform sampler2D u_grad;
uniform sampler2D u_magnitude;
out vec4 o_offset;
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    load_window(u_magnitude, p);
    vec2 g = texelFetch(u_grad, p, 0).rg;
    bool xaxis = abs(g.x) >= abs(g.y);
    float a = xaxis ? WIN(-1, 0) : WIN(0, -1);
    float b = WIN(0, 0);
    float c = xaxis ? WIN(1, 0) : WIN(0, 1);
    float den = a - 2.0 * b + c;
    float t = den < -1e-6 * max(b, 1.0) ? clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
    float on = texelFetch(u_edges, p, 0).r > 0.5 ? 1.0 : 0.0;
    o_offset = vec4(on * (xaxis ? vec2(t, 0.0) : vec2(0.0, t)), 0.0, 0.0);
}
