// Stage 0: scene -> G-buffer. Positions go through the float64-composed model-view matrix (cast to
// float32 once per draw), so the GPU only ever sees camera-relative coordinates.
// A skinned or morphed item is posed once per frame by shaders/deform.vert (transform feedback)
// into its posed buffer, which this stage reads as in_position / in_normal like a static mesh's.
// CAPTURE: the view-space position is an output (transform feedback, tests).
// ANCHOR_OUT: the model anchor of dither.anchor 'surface' on a posed scene (docs/algorithm.md,
// "Dither anchors"): the rest-pose vertex (in_anchor_position / normal: the item's rest buffers,
// before morph deltas and skinning) through u_anchor_matrix, the item's rest-pose transform
// relative to the scene's rest centre (float64-composed on the CPU, passes/model_anchor.py).
// MOTION_OUT: the motion vector (passes/motion.py): the vertex in the previous pose
// (in_prev_position: a rigid item's own vertex, a deforming item's posed on the CPU for that
// pose) through the previous camera and item transform.
in vec3 in_position;
in vec3 in_normal;
#ifdef HAS_UV
in vec2 in_uv;
out vec2 v_uv;
#endif
#ifdef HAS_COLOR
in vec4 in_color;
out vec4 v_color;
#endif
uniform mat4 u_model_view;
uniform mat3 u_normal_matrix;
uniform mat4 u_proj;          // includes the y flip (row 0 = top) and the block-grid mapping
out vec3 v_normal;
out float v_depth;
#ifdef CAPTURE
out vec3 v_view_position;
#endif
#ifdef ANCHOR_OUT
in vec3 in_anchor_position;
in vec3 in_anchor_normal;
uniform mat4 u_anchor_matrix;
uniform mat3 u_anchor_normal_matrix;
out vec3 v_anchor;
out vec3 v_anchor_normal;
#endif
#ifdef TEXEL_SNAP
out vec3 v_view_pos;              // the surface texels' lighting position (gbuffer.frag)
#endif
#ifdef MOTION_OUT
in vec3 in_prev_position;
uniform mat4 u_prev_model_view;   // previous camera's view @ previous item transform
uniform mat4 u_prev_proj;         // previous camera's projection (no y flip, no block mapping)
out vec4 v_prev_clip;
out float v_prev_depth;
#endif

void main() {
    vec3 pos = in_position;
    vec3 nrm = in_normal;
    vec4 p = u_model_view * vec4(pos, 1.0);
    v_normal = u_normal_matrix * nrm;
    v_depth = -p.z;
#ifdef TEXEL_SNAP
    v_view_pos = p.xyz;
#endif
#ifdef CAPTURE
    v_view_position = p.xyz;
#endif
#ifdef ANCHOR_OUT
    v_anchor = (u_anchor_matrix * vec4(in_anchor_position, 1.0)).xyz;
    v_anchor_normal = u_anchor_normal_matrix * in_anchor_normal;
#endif
#ifdef MOTION_OUT
    vec4 pv = u_prev_model_view * vec4(in_prev_position, 1.0);
    v_prev_clip = u_prev_proj * pv;
    v_prev_depth = -pv.z;
#endif
#ifdef HAS_UV
    v_uv = in_uv;
#endif
#ifdef HAS_COLOR
    v_color = in_color;
#endif
    gl_Position = u_proj * p;
}
