// Stage 4: Sobel, eq. (4) (y down: gy > 0 where the image gets brighter downwards), and the
// magnitude of eq. (5). Replicate border, as OpenCV's Canny.
#define WIN_R 1
#include "common/window.glsl"
uniform sampler2D u_blur;
layout(location = 0) out vec4 o_grad;       // gx, gy
layout(location = 1) out vec4 o_magnitude;  // sqrt(gx^2 + gy^2)
void main() {
    load_window(u_blur, ivec2(gl_FragCoord.xy));
    float gx = (WIN(1, -1) - WIN(-1, -1)) + 2.0 * (WIN(1, 0) - WIN(-1, 0)) + (WIN(1, 1) - WIN(-1, 1));
    float gy = (WIN(-1, 1) - WIN(-1, -1)) + 2.0 * (WIN(0, 1) - WIN(0, -1)) + (WIN(1, 1) - WIN(1, -1));
    o_grad = vec4(gx, gy, 0.0, 0.0);
    o_magnitude = vec4(sqrt(gx * gx + gy * gy), 0.0, 0.0, 0.0);
}
