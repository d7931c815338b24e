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
#ifdef TEXEL_SNAP
// pixelate.grid 'surface' (docs/algorithm.md, "Surface texels"; needs ANCHOR_OUT): the surface
// attributes (normal, texture coordinates, vertex colour) are taken at the centre of this
// pixel's texel instead of the pixel: texel = a square cell of the model anchor's dominant-axis
// plane, of one world size (the dither anchor's orthographic rule, dither_anchor.frag: one
// to two blocks at the target depth; in perspective nearer texels look larger, as a texture). The attributes are affine in the anchor position over a triangle, so the value at the
// centre is the pixel's plus the screen offset that moves the anchor there (solved from the
// screen derivatives of the anchor) times the attribute's derivatives: every pixel of a texel
// on one triangle gets the same values, whatever the camera.
uniform float u_texel_cell;       // the texel's world size
in vec3 v_view_pos;
// the view-space position and normal of the texel centre: what the lighting shades
// (lighting.frag, TEXEL_POSITION), so a texel is lit as one point; o_normal_depth keeps the
// pixel's own normal (the geometry edges compare neighbouring pixels' surfaces, not texels)
layout(location = TEXEL_LOCATION) out vec4 o_texel_position;
layout(location = TEXEL_NORMAL_LOCATION) out vec4 o_texel_normal;
vec2 plane_of(vec3 p, int axis) { return axis == 0 ? p.yz : (axis == 1 ? p.xz : p.xy); }
#endif

void main() {
    vec3 n = v_normal;
#ifdef HAS_UV
    vec2 uv = v_uv;
#endif
#ifdef HAS_COLOR
    vec4 vcol = v_color;
#endif
#ifdef TEXEL_SNAP
    // derivatives first, in uniform control flow (before any discard)
    vec3 pdx = dFdx(v_anchor), pdy = dFdy(v_anchor);
    vec3 an0 = abs(v_anchor_normal);
    int ax = (an0.x >= an0.y && an0.x >= an0.z) ? 0 : (an0.y >= an0.z ? 1 : 2);
    float cell = u_texel_cell;
    vec2 q = plane_of(v_anchor, ax);
    vec2 d = (floor(q / cell) + 0.5) * cell - q;          // to the texel centre, in the plane
    vec2 a = plane_of(pdx, ax), b = plane_of(pdy, ax);
    float det = a.x * b.y - a.y * b.x;
    // screen offset (pixels) that moves the anchor to the centre: s a + t b = d (Cramer);
    // none where the plane is seen edge-on or the centre is far off (more than 64 pixels)
    vec2 st = abs(det) > 1e-8 * cell * cell ?
        vec2(d.x * b.y - d.y * b.x, a.x * d.y - a.y * d.x) / det : vec2(0.0);
    if (any(isnan(st)) || any(greaterThan(abs(st), vec2(64.0)))) st = vec2(0.0);
    vec3 tn = n + st.x * dFdx(v_normal) + st.y * dFdy(v_normal);
    vec3 snapped_anchor = v_anchor + st.x * pdx + st.y * pdy;
    o_texel_position = vec4(v_view_pos + st.x * dFdx(v_view_pos) + st.y * dFdy(v_view_pos), 1.0);
#ifdef HAS_UV
    vec2 uvdx = dFdx(v_uv), uvdy = dFdy(v_uv);
    uv += st.x * uvdx + st.y * uvdy;
    // the texture filtered over the texel, whatever the view: the texture coordinates' change
    // along the texel's two sides (their derivatives along the plane, times the cell)
    if (st != vec2(0.0)) {
        vec2 g1 = (uvdx * b.y - uvdy * a.y) / det * cell;
        vec2 g2 = (uvdy * a.x - uvdx * b.x) / det * cell;
        uvdx = g1;
        uvdy = g2;
    }
#endif
#ifdef HAS_COLOR
    vcol += st.x * dFdx(v_color) + st.y * dFdy(v_color);
#endif
#endif
    vec4 kd = u_base_color;
#ifdef HAS_TEXTURE
#ifdef TEXEL_SNAP
    kd *= textureGrad(u_texture, uv, uvdx, uvdy);
#else
    kd *= texture(u_texture, uv);
#endif
#endif
#ifdef HAS_COLOR
    kd *= vcol;
#endif
    if (kd.a < u_alpha_cutoff) discard;
    float len2 = dot(n, n);
    // normalize() is undefined for a zero vector (GLSL 4.60, 8.5): keep 0, lighting uses v.
    n = len2 > 1e-30 ? n * inversesqrt(len2) : vec3(0.0);
    if (!gl_FrontFacing) n = -n;   // back faces of double-sided surfaces light like front faces
#ifdef TEXEL_SNAP
    float tlen2 = dot(tn, tn);
    tn = tlen2 > 1e-30 ? tn * inversesqrt(tlen2) : vec3(0.0);
    o_texel_normal = vec4(gl_FrontFacing ? tn : -tn, 0.0);
#endif
    o_albedo = vec4(to_codes(srgb_encode(kd.rgb)), clamp(kd.a, 0.0, 1.0));
    o_normal_depth = vec4(n, v_depth);
    o_id = vec4(u_object_id, 0.0, 0.0, 0.0);
#ifdef ANCHOR_OUT
    vec3 an = abs(v_anchor_normal);
    float axis = (an.x >= an.y && an.x >= an.z) ? 1.0 : (an.y >= an.z ? 2.0 : 3.0);
#ifdef TEXEL_SNAP
    o_anchor = vec4(snapped_anchor, u_anchor_valid ? axis : 0.0);   // the texel's centre
#else
    o_anchor = vec4(v_anchor, u_anchor_valid ? axis : 0.0);
#endif
#endif
#ifdef MOTION_OUT
    vec2 ndc = v_prev_clip.xy / v_prev_clip.w;
    o_motion = vec4((ndc.x + 1.0) * 0.5 * u_full_size.x, (1.0 - ndc.y) * 0.5 * u_full_size.y,
                    v_prev_depth, 1.0);
#endif
}
