// Stage 0: albedo (kd, stored sRGB-encoded in 8 bits; alpha), view-space unit normal facing the camera, linear depth
// and object id (docs/algorithm.md).
#include "common/srgb.glsl"
in vec3 v_normal;
in float v_depth;
#ifdef HAS_UV
in vec2 v_uv;
#endif
#ifdef HAS_COLOR
in vec4 v_color;
#endif
uniform vec4 u_base_color;    // linear
#ifdef HAS_TEXTURE
uniform sampler2D u_texture;  // GL_SRGB8_ALPHA8: sampled values are linear
#endif
uniform float u_alpha_cutoff; // < 0: opaque
uniform float u_object_id;

layout(location = 0) out vec4 o_albedo;
layout(location = 1) out vec4 o_normal_depth;
layout(location = 2) out vec4 o_id;
#ifdef ANCHOR_OUT
// the model anchor (gbuffer.vert): xyz = the rest-pose position relative to the scene's rest
// centre; w = 1 + the dominant axis of the rest-pose normal (x, y, z; ties: x, then y), or 0
// where the item has no valid anchor (its blocks keep the screen anchor)
in vec3 v_anchor;
in vec3 v_anchor_normal;
uniform bool u_anchor_valid;
layout(location = 3) out vec4 o_anchor;
#endif
#ifdef MOTION_OUT
// the motion vector (docs/algorithm.md, "Motion vectors"): where this surface point was in the
// previous frame, xy in pixels of the full frame (x right, y down, pixel (i, j) spans [i, i + 1)
// x [j, j + 1): a pixel centre is at + 0.5), z = its view depth then, w = 1 (0: background)
in vec4 v_prev_clip;
in float v_prev_depth;
uniform vec2 u_full_size;
layout(location = MOTION_LOCATION) out vec4 o_motion;
#endif

void main() {
    vec4 kd = u_base_color;
#ifdef HAS_TEXTURE
    kd *= texture(u_texture, v_uv);
#endif
#ifdef HAS_COLOR
    kd *= v_color;
#endif
    if (kd.a < u_alpha_cutoff) discard;
    vec3 n = v_normal;
    float len2 = dot(n, n);
    // normalize() is undefined for a zero vector (GLSL 4.60, 8.5): keep 0, lighting uses v.
    n = len2 > 1e-30 ? n * inversesqrt(len2) : vec3(0.0);
    if (!gl_FrontFacing) n = -n;   // back faces of double-sided surfaces light like front faces
    o_albedo = vec4(to_codes(srgb_encode(kd.rgb)), clamp(kd.a, 0.0, 1.0));
    o_normal_depth = vec4(n, v_depth);
    o_id = vec4(u_object_id, 0.0, 0.0, 0.0);
#ifdef ANCHOR_OUT
    vec3 an = abs(v_anchor_normal);
    float axis = (an.x >= an.y && an.x >= an.z) ? 1.0 : (an.y >= an.z ? 2.0 : 3.0);
    o_anchor = vec4(v_anchor, u_anchor_valid ? axis : 0.0);
#endif
#ifdef MOTION_OUT
    vec2 ndc = v_prev_clip.xy / v_prev_clip.w;
    o_motion = vec4((ndc.x + 1.0) * 0.5 * u_full_size.x, (1.0 - ndc.y) * 0.5 * u_full_size.y,
                    v_prev_depth, 1.0);
#endif
}
