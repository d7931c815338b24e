// Stage 7b: geometry edges from the G-buffer: object-id change, relative depth jump (background
// counts as a jump) or normal angle, against the right and lower neighbours; the edge goes on the
// pixel nearer the camera (docs/algorithm.md).
#include "common/pixel.glsl"
uniform sampler2D u_normal_depth;
uniform sampler2D u_id;
uniform float u_depth_threshold;
uniform float u_cos_normal;     // cos(normal_threshold)
uniform bool u_use_ids;
out vec4 o_edge;

bool jump(vec4 a, float ida, vec4 b, float idb) {
    bool ca = a.w > 0.0, cb = b.w > 0.0;
    if (ca != cb) return true;
    if (!ca) return false;
    if (u_use_ids && ida != idb) return true;
    if (abs(a.w - b.w) > u_depth_threshold * min(a.w, b.w)) return true;
    return dot(a.xyz, b.xyz) < u_cos_normal;
}

// Is p on the near side of a discontinuity with q? Ties go to the upper/left pixel
// (tie_ok is true for the right and lower neighbours).
bool near_side(vec4 a, float ida, ivec2 q, ivec2 size, bool tie_ok) {
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) return false;
    vec4 b = texelFetch(u_normal_depth, q, 0);
    float idb = texelFetch(u_id, q, 0).r;
    if (!jump(a, ida, b, idb)) return false;
    float za = a.w > 0.0 ? a.w : 3.0e38, zb = b.w > 0.0 ? b.w : 3.0e38;
    return za < zb || (tie_ok && za == zb);
}

void main() {
    ivec2 p = frag_pixel();
    ivec2 size = textureSize(u_normal_depth, 0);
    vec4 a = texelFetch(u_normal_depth, p, 0);
    float ida = texelFetch(u_id, p, 0).r;
    bool e = false;
    for (int k = 0; k < 4 && !e; ++k) {
        ivec2 d = k == 0 ? ivec2(1, 0) : k == 1 ? ivec2(0, 1) : k == 2 ? ivec2(-1, 0) : ivec2(0, -1);
        e = near_side(a, ida, p + d, size, k < 2);
    }
    o_edge = vec4(e ? 1.0 : 0.0);
}
