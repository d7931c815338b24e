// Skinning and morphing, once per pose, on the GL 4.3 path: one invocation per vertex of a
// deforming item, reading its rest-pose buffers and writing the posed object-space position
// and normal into its posed buffers (shader storage here; the G-buffer's vertex buffers after
// a GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT barrier). The same equations as deform.vert
// (common/deform.glsl); llvmpipe runs a compute dispatch on every core, the vertex stage of a
// transform feedback draw on one (docs/animation.md, "On the GPU").
layout(local_size_x = DEFORM_GROUP) in;
#include "common/deform.glsl"
// tightly packed n x 3 float32 (std430 would pad a vec3 array to 16 bytes)
layout(std430, binding = 0) readonly buffer RestPositions { float rest_position[]; };
layout(std430, binding = 1) readonly buffer RestNormals { float rest_normal[]; };
#ifdef HAS_SKIN
#ifdef SHARED_BLENDS
// the blended matrix B (eq. A2) of each distinct (joints, weights) row, composed per pose on
// the CPU (passes/deform.py, SharedBlends): the vertex's row index, and 3 rows of B per entry
layout(std430, binding = 2) readonly buffer BlendIndex { uint blend_index[]; };
layout(std430, binding = 3) readonly buffer BlendRows { vec4 blend_rows[]; };
#else
// four uint16 joint indices per vertex (two per word, the lower index in the low half)
layout(std430, binding = 2) readonly buffer Joints0 { uvec2 joints0[]; };
layout(std430, binding = 3) readonly buffer Weights0 { vec4 weights0[]; };
#ifdef SKIN_8
layout(std430, binding = 4) readonly buffer Joints1 { uvec2 joints1[]; };
layout(std430, binding = 5) readonly buffer Weights1 { vec4 weights1[]; };
#endif
#endif
#endif
layout(std430, binding = 6) writeonly buffer PosedPositions { float posed_position[]; };
layout(std430, binding = 7) writeonly buffer PosedNormals { float posed_normal[]; };
uniform int u_first;      // the first vertex of this dispatch (a dispatch holds 65535 groups)
uniform int u_vertices;   // the item's vertex count

uvec4 unpack_joints(uvec2 v) {
    return uvec4(v.x & 0xFFFFu, v.x >> 16, v.y & 0xFFFFu, v.y >> 16);
}

void main() {
    int v = u_first + int(gl_GlobalInvocationID.x);
    if (v >= u_vertices) return;
    vec3 pos = vec3(rest_position[3 * v], rest_position[3 * v + 1], rest_position[3 * v + 2]);
    vec3 nrm = vec3(rest_normal[3 * v], rest_normal[3 * v + 1], rest_normal[3 * v + 2]);
#ifdef HAS_MORPH
    add_morph(v, pos, nrm);
#endif
#ifdef HAS_SKIN
#ifdef SHARED_BLENDS
    uint b = 3u * blend_index[v];
    apply_blend(blend_rows[b], blend_rows[b + 1u], blend_rows[b + 2u], pos, nrm);
#else
    vec4 r0 = vec4(0.0), r1 = vec4(0.0), r2 = vec4(0.0);   // rows of the blended matrix B
    add_joints(unpack_joints(joints0[v]), weights0[v], r0, r1, r2);
#ifdef SKIN_8
    add_joints(unpack_joints(joints1[v]), weights1[v], r0, r1, r2);
#endif
    apply_blend(r0, r1, r2, pos, nrm);
#endif
#endif
    posed_position[3 * v] = pos.x;
    posed_position[3 * v + 1] = pos.y;
    posed_position[3 * v + 2] = pos.z;
    posed_normal[3 * v] = nrm.x;
    posed_normal[3 * v + 1] = nrm.y;
    posed_normal[3 * v + 2] = nrm.z;
}
