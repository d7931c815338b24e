// Stage 5: non-maximum suppression and double threshold with OpenCV's rules
// (imgproc/src/canny.cpp): sectors by tan(22.5 deg) = 13573 / 2^15; horizontal keeps
// m > left && m >= right, vertical m > up && m >= down, diagonals strictly greater; neighbours
// outside the image are 0; candidate m > low, strong m > high. With INTEGER (edge.canny_8bit:
// the gradients are integers) every comparison is OpenCV's integer arithmetic on m^2 = gx^2 + gy^2
// against floor(low^2), floor(high^2); m^2 is recovered exactly as round(m * m) (m^2 < 2^21).
#define WIN_R 1
#include "common/window.glsl"
uniform sampler2D u_grad;
uniform sampler2D u_magnitude;
uniform float u_low;
uniform float u_high;
uniform int u_low2;
uniform int u_high2;
layout(location = 0) out vec4 o_nms;     // m where kept and m > low, else 0
layout(location = 1) out vec4 o_class;   // 0 none, 0.5 candidate, 1 strong (R8)
#ifdef LIST
#include "common/candidates.glsl"
#endif

#ifdef INTEGER
#define MTYPE int
#define M(i, j) int(round(WIN(i, j) * WIN(i, j)))
#else
#define MTYPE float
#define M(i, j) WIN(i, j)
#endif

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_magnitude, 0);
    load_window(u_magnitude, p);
    // neighbours outside the image count as 0 (OpenCV pads the magnitude with zeros)
    if (p.x == 0) { WIN(-1, -1) = 0.0; WIN(-1, 0) = 0.0; WIN(-1, 1) = 0.0; }
    if (p.y == 0) { WIN(-1, -1) = 0.0; WIN(0, -1) = 0.0; WIN(1, -1) = 0.0; }
    if (p.x == size.x - 1) { WIN(1, -1) = 0.0; WIN(1, 0) = 0.0; WIN(1, 1) = 0.0; }
    if (p.y == size.y - 1) { WIN(-1, 1) = 0.0; WIN(0, 1) = 0.0; WIN(1, 1) = 0.0; }
    vec2 g = texelFetch(u_grad, p, 0).rg;
#ifdef INTEGER
    ivec2 gi = ivec2(round(g));
    int m = M(0, 0);
    bool is_cand = m > u_low2;
    int ax = abs(gi.x), ay = abs(gi.y) << 15;
    int tg22x = ax * 13573;
    bool horiz = ay < tg22x, vert = ay > tg22x + (ax << 16);
    bool neg = (gi.x ^ gi.y) < 0;
#else
    float m = M(0, 0);
    bool is_cand = m > u_low;
    float ax = abs(g.x), ay = abs(g.y) * 32768.0;
    bool horiz = ay < ax * 13573.0, vert = ay > ax * (13573.0 + 65536.0);
    bool neg = g.x * g.y < 0.0;
#endif
    // the two neighbours along the gradient sector (s = -1 when gx, gy have opposite signs)
    MTYPE before = horiz ? M(-1, 0) : vert ? M(0, -1) : neg ? M(1, -1) : M(-1, -1);
    MTYPE after = horiz ? M(1, 0) : vert ? M(0, 1) : neg ? M(-1, 1) : M(1, 1);
    bool keep = is_cand && m > before && ((horiz || vert) ? m >= after : m > after);
#ifdef INTEGER
    bool strong = m > u_high2;
#else
    bool strong = m > u_high;
#endif
#ifdef LIST
    if (keep) {
        uint pix = uint(p.y * size.x + p.x);
        uint k = atomicAdd(counts[0], 1u);
        cand[k] = pix | (strong ? STRONG_BIT : 0u);
        slot[pix] = k + 1u;
        L[k] = k;
    }
#endif
#ifdef DEPTH_MASK
    gl_FragDepth = keep ? 0.0 : 1.0;   // the candidate mask of the growth passes
#endif
    o_nms = vec4(keep ? WIN(0, 0) : 0.0, 0.0, 0.0, 0.0);
    o_class = vec4(keep ? (strong ? 1.0 : 0.5) : 0.0, 0.0, 0.0, 0.0);
}
