// Stage 8b (docs/algorithm.md, "Geometry outlines"): outlines exactly one block wide from the
// G-buffer samples at the block centres. Two 4-neighbour blocks are discontinuous where exactly
// one is background, their object ids differ (u_use_ids), either sample is farther than
// u_depth_threshold * min(z) from the other's tangent plane, or their normals differ by more
// than the normal threshold (a crease: convex where (n_a - n_b) . (p_a - p_b) > 0). The nearer
// block of a discontinuous pair is marked (ties: the upper / left block); o.r = outline,
// o.g = highlight (a convex crease, HIGHLIGHT on, and no other reason for an outline).
uniform sampler2D u_normal_depth;
uniform sampler2D u_id;
uniform int u_P;
uniform bool u_block_gbuffer;
uniform ivec2 u_full_size;
uniform ivec2 u_blocks;
uniform vec2 u_half_extent;
uniform bool u_ortho;
uniform vec2 u_pixel_offset;        // a snapped camera's lens shift (Camera.pixel_offset)
uniform ivec2 u_tile;               // a sprite atlas page (pixelview/atlas.py): the tiles' pitch,
uniform ivec2 u_frame;              // and each tile's frame size; u_tile = 0: a frame of its own
uniform float u_depth_threshold;
uniform float u_cos_normal;
uniform bool u_use_ids;
uniform bool u_highlight;
out vec4 o_class;

struct Sample { vec3 n; float z; float id; vec3 p; };

Sample fetch(ivec2 b) {
    ivec2 c = u_block_gbuffer ? b * u_P + u_P / 2 : min(b * u_P + u_P / 2, u_full_size - 1);
    ivec2 t = u_block_gbuffer ? b : c;
    vec4 nd = texelFetch(u_normal_depth, t, 0);
    Sample s;
    s.n = nd.xyz;
    s.z = nd.w;
    s.id = texelFetch(u_id, t, 0).r;
    // the view position from the sample's pixel in its own frame (on a page: within its tile)
    ivec2 cl = u_tile.x > 0 ? c - (c / max(u_tile, ivec2(1))) * u_tile : c;
    vec2 fsz = vec2(u_tile.x > 0 ? u_frame : u_full_size);
    vec2 pc = vec2(cl) + u_pixel_offset;
    vec2 ndc = vec2((pc.x + 0.5) / fsz.x * 2.0 - 1.0,
                    1.0 - (pc.y + 0.5) / fsz.y * 2.0);
    s.p = u_ortho ? vec3(ndc * u_half_extent, -s.z) : vec3(ndc * u_half_extent * s.z, -s.z);
    return s;
}

// 0: continuous, 1: outline (silhouette, id, depth, concave crease), 2: convex crease
int kind(Sample a, Sample b) {
    bool ca = a.z > 0.0, cb = b.z > 0.0;
    if (ca != cb) return 1;
    if (!ca) return 0;
    if (u_use_ids && a.id != b.id) return 1;
    vec3 d = b.p - a.p;
    bool na = dot(a.n, a.n) > 0.0, nb = dot(b.n, b.n) > 0.0;
    float da = na ? abs(dot(a.n, d)) : abs(a.z - b.z);
    float db = nb ? abs(dot(b.n, d)) : abs(a.z - b.z);
    if (max(da, db) > u_depth_threshold * min(a.z, b.z)) return 1;
    if (na && nb && dot(a.n, b.n) < u_cos_normal)
        return (u_highlight && dot(a.n - b.n, a.p - b.p) > 0.0) ? 2 : 1;
    return 0;
}

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    Sample a = fetch(b);
    float za = a.z > 0.0 ? a.z : 3.0e38;
    bool outline = false, high = false;
    for (int k = 0; k < 4; ++k) {
        ivec2 d = k == 0 ? ivec2(1, 0) : k == 1 ? ivec2(0, 1) : k == 2 ? ivec2(-1, 0) : ivec2(0, -1);
        ivec2 q = b + d;
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, u_blocks))) continue;
        Sample s = fetch(q);
        int c = kind(a, s);
        if (c == 0) continue;
        float zb = s.z > 0.0 ? s.z : 3.0e38;
        if (za < zb || (k < 2 && za == zb)) {
            if (c == 1) outline = true; else high = true;
        }
    }
    o_class = vec4(outline ? 1.0 : 0.0, (high && !outline) ? 1.0 : 0.0, 0.0, 1.0);
}
