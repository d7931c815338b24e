// Skinning and morphing, once per pose, on the GL 3.3 path: run by transform feedback over a
// deforming item's vertices (rasterizer discard), writing the posed object-space position and
// normal into the item's posed buffers, which the ordinary static G-buffer program then draws
// (docs/animation.md, "On the GPU"; on GL 4.3 deform.comp does the same as a compute shader).
#include "common/deform.glsl"
in vec3 in_position;
in vec3 in_normal;
#ifdef HAS_SKIN
in uvec4 in_joints0;
in vec4 in_weights0;
#ifdef SKIN_8
in uvec4 in_joints1;
in vec4 in_weights1;
#endif
#endif
out vec3 v_position;               // posed, object space (the item's transform not applied)
out vec3 v_normal;                 // posed, object space, not normalised

void main() {
    vec3 pos = in_position;
    vec3 nrm = in_normal;
#ifdef HAS_MORPH
    add_morph(gl_VertexID, pos, nrm);
#endif
#ifdef HAS_SKIN
    vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);   // rows of the blended matrix B
    add_joints(in_joints0, in_weights0, r0, r1, r2);
#ifdef SKIN_8
    add_joints(in_joints1, in_weights1, r0, r1, r2);
#endif
    apply_blend(r0, r1, r2, pos, nrm);
#endif
    v_position = pos;
    v_normal = nrm;
    gl_Position = vec4(pos, 1.0);
}
