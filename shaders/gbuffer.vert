// Stage 0: scene -> G-buffer. Positions go through the float64-composed model-view matrix (cast to
// float32 once per draw), so the GPU only ever sees camera-relative coordinates.
// HAS_MORPH: morph target deltas added (docs/animation.md, eq. A1); HAS_SKIN: linear blend
// skinning (eq. A2), normals through the cofactor of the blended matrix (eq. A3). A static mesh
// compiles neither. CAPTURE: the view-space position is an output (transform feedback, tests).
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
#ifdef HAS_SKIN
in uvec4 in_joints0;
in vec4 in_weights0;
#ifdef SKIN_8
in uvec4 in_joints1;
in vec4 in_weights1;
#endif
uniform sampler2D u_joints;        // RGBA32F, 4 x (J + 1): texel (c, j) = column c of joint j
#endif
#ifdef HAS_MORPH
uniform sampler2D u_morph_deltas;  // RGBA32F, row-major texels: (target, vertex, [pos, normal])
uniform sampler2D u_morph_weights; // R32F, T x 1
uniform int u_morph_count;
uniform int u_morph_vertices;
#endif
uniform mat4 u_model_view;
uniform mat3 u_normal_matrix;
uniform mat4 u_proj;          // includes the y flip (row 0 = top) and the block-grid mapping
out vec3 v_normal;
out float v_depth;
#ifdef CAPTURE
out vec3 v_view_position;
#endif

#ifdef HAS_MORPH
vec4 morph_texel(int i) {
    int w = textureSize(u_morph_deltas, 0).x;
    return texelFetch(u_morph_deltas, ivec2(i % w, i / w), 0);
}
#endif

#ifdef HAS_SKIN
mat4 joint(uint j) {
    int r = int(j);
    return mat4(texelFetch(u_joints, ivec2(0, r), 0), texelFetch(u_joints, ivec2(1, r), 0),
                texelFetch(u_joints, ivec2(2, r), 0), texelFetch(u_joints, ivec2(3, r), 0));
}
#endif

void main() {
    vec3 pos = in_position;
    vec3 nrm = in_normal;
#ifdef HAS_MORPH
    int stride = MORPH_STRIDE;   // 1: position deltas only; 2: position and normal deltas
    for (int t = 0; t < u_morph_count; ++t) {
        float w = texelFetch(u_morph_weights, ivec2(t, 0), 0).r;
        if (w == 0.0) continue;
        int i = (t * u_morph_vertices + gl_VertexID) * stride;
        pos += w * morph_texel(i).xyz;
        if (stride == 2) nrm += w * morph_texel(i + 1).xyz;
    }
#endif
#ifdef HAS_SKIN
    mat4 b = in_weights0.x * joint(in_joints0.x) + in_weights0.y * joint(in_joints0.y)
           + in_weights0.z * joint(in_joints0.z) + in_weights0.w * joint(in_joints0.w);
#ifdef SKIN_8
    b += in_weights1.x * joint(in_joints1.x) + in_weights1.y * joint(in_joints1.y)
       + in_weights1.z * joint(in_joints1.z) + in_weights1.w * joint(in_joints1.w);
#endif
    pos = (b * vec4(pos, 1.0)).xyz;
    // the cofactor matrix is det(A) A^-T: the inverse transpose without a division, exact
    // for the non-uniform scale a blend of rotations produces; sign(det) keeps the side
    mat3 a = mat3(b);
    mat3 cof = mat3(cross(a[1], a[2]), cross(a[2], a[0]), cross(a[0], a[1]));
    nrm = cof * nrm * (dot(a[0], cross(a[1], a[2])) < 0.0 ? -1.0 : 1.0);
#endif
    vec4 p = u_model_view * vec4(pos, 1.0);
    v_normal = u_normal_matrix * nrm;
    v_depth = -p.z;
#ifdef CAPTURE
    v_view_position = p.xyz;
#endif
#ifdef HAS_UV
    v_uv = in_uv;
#endif
#ifdef HAS_COLOR
    v_color = in_color;
#endif
    gl_Position = u_proj * p;
}
