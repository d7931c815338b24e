// The posing equations of the deform passes (docs/animation.md, "On the GPU"), shared by
// deform.vert (transform feedback, the GL 3.3 path) and deform.comp (a compute shader, GL 4.3):
// HAS_MORPH: morph target deltas added (eq. A1); HAS_SKIN: linear blend skinning (eq. A2),
// normals through the cofactor of the blended matrix (eq. A3).
#ifdef HAS_SKIN
#ifdef JOINT_ROWS
// the rows in a uniform block when they fit (3 x (J + 1) vec4: row r of joint j at 3 j + r):
// llvmpipe loads a uniform far faster than it runs a texel fetch
layout(std140) uniform Joints { vec4 u_joint_rows[JOINT_ROWS]; };
#define JOINT_ROW(r, k) u_joint_rows[3 * (k) + (r)]
#else
uniform sampler2D u_joints;        // RGBA32F, 3 x (J + 1): texel (r, j) = row r of joint j
#define JOINT_ROW(r, k) texelFetch(u_joints, ivec2(r, k), 0)
#endif
#endif
#ifdef HAS_MORPH
uniform sampler2D u_morph_deltas;  // RGBA32F, row-major texels: (target, vertex, [pos, normal])
uniform sampler2D u_morph_weights; // R32F, T x 1
uniform int u_morph_count;
uniform int u_morph_vertices;

vec4 morph_texel(int i) {
    int w = textureSize(u_morph_deltas, 0).x;
    return texelFetch(u_morph_deltas, ivec2(i % w, i / w), 0);
}

// eq. A1: the weighted deltas of vertex ``v`` added to its rest position and normal
void add_morph(int v, inout vec3 pos, inout vec3 nrm) {
    int stride = MORPH_STRIDE;   // 1: position deltas only; 2: position and normal deltas
    for (int t = 0; t < u_morph_count; ++t) {
        float w = texelFetch(u_morph_weights, ivec2(t, 0), 0).r;
        if (w == 0.0) continue;
        int i = (t * u_morph_vertices + v) * stride;
        pos += w * morph_texel(i).xyz;
        if (stride == 2) nrm += w * morph_texel(i + 1).xyz;
    }
}
#endif

#ifdef HAS_SKIN
// the three rows of joint j's affine matrix, weighted into r0..r2; an influence of weight 0
// (most vertices use fewer than their slots) costs no fetch
void add_joint(uint j, float w, inout vec4 r0, inout vec4 r1, inout vec4 r2) {
    if (w == 0.0) return;
    int k = int(j);
    r0 += w * JOINT_ROW(0, k);
    r1 += w * JOINT_ROW(1, k);
    r2 += w * JOINT_ROW(2, k);
}

void add_joints(uvec4 j, vec4 w, inout vec4 r0, inout vec4 r1, inout vec4 r2) {
    add_joint(j.x, w.x, r0, r1, r2);
    add_joint(j.y, w.y, r0, r1, r2);
    add_joint(j.z, w.z, r0, r1, r2);
    add_joint(j.w, w.w, r0, r1, r2);
}

// eqs. A2, A3: the blended matrix B (rows r0..r2) applied to the position, its cofactor to
// the normal. The cofactor matrix is det(A) A^-T: the inverse transpose without a division,
// exact for the non-uniform scale a blend of rotations produces; sign(det) keeps the side.
// With A's rows a_i: cof(A) = [a1 x a2, a2 x a0, a0 x a1] as rows (cof(A^T) = cof(A)^T)
void apply_blend(vec4 r0, vec4 r1, vec4 r2, inout vec3 pos, inout vec3 nrm) {
    vec4 p4 = vec4(pos, 1.0);
    pos = vec3(dot(r0, p4), dot(r1, p4), dot(r2, p4));
    vec3 a0 = r0.xyz, a1 = r1.xyz, a2 = r2.xyz;
    vec3 c0 = cross(a1, a2), c1 = cross(a2, a0), c2 = cross(a0, a1);
    nrm = vec3(dot(c0, nrm), dot(c1, nrm), dot(c2, nrm)) * (dot(a0, c0) < 0.0 ? -1.0 : 1.0);
}
#endif
