// Stage 8: one fragment per block. Block colour by MODE_CENTER (the centre pixel), MODE_AVERAGE
// (mean in linear light) or MODE_EDGE_AWARE (mean in linear light of the pixels 4-connected to
// the centre through non-edge pixels of the block: never mixes two sides of an edge).
// u_color holds 8-bit sRGB codes, decoded exactly by table. Alpha = coverage of the centre pixel.
// PIXEL_P = PixelSize (compile-time: llvmpipe unrolls the block loops).
#include "common/srgb.glsl"
#define u_P PIXEL_P
uniform ivec2 u_full_size;
uniform sampler2D u_color;
#ifdef MODE_EDGE_AWARE
uniform sampler2D u_edges;
#endif
out vec4 o_block;

#ifdef MODE_EDGE_AWARE
// 64-bit rows as uvec2 (x: columns 0..31, y: columns 32..63).
uvec2 bit64(int c) { return c < 32 ? uvec2(1u << uint(c), 0u) : uvec2(0u, 1u << uint(max(c - 32, 0))); }
bool test64(uvec2 v, int c) { return c < 32 ? ((v.x >> uint(c)) & 1u) != 0u : ((v.y >> uint(max(c - 32, 0))) & 1u) != 0u; }
uvec2 shl64(uvec2 v) { return uvec2(v.x << 1u, (v.y << 1u) | (v.x >> 31u)); }
uvec2 shr64(uvec2 v) { return uvec2((v.x >> 1u) | (v.y << 31u), v.y >> 1u); }
#endif

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 o = b * u_P;
    ivec2 e = min(o + u_P, u_full_size);               // exclusive: partial border blocks
    ivec2 c = min(o + u_P / 2, u_full_size - 1);
    vec4 center = texelFetch(u_color, c, 0);
#if defined(MODE_AVERAGE)
    vec3 s = vec3(0.0);
    for (int y = 0; y < u_P; ++y)
        for (int x = 0; x < u_P; ++x) {
            ivec2 q = o + ivec2(x, y);
            float inside = float(all(lessThan(q, e)));
            s += inside * decode_codes(texelFetch(u_color, min(q, u_full_size - 1), 0).rgb);
        }
    vec2 n = vec2(e - o);
    o_block = vec4(srgb_encode(s / (n.x * n.y)), center.a);
#elif defined(MODE_EDGE_AWARE)
    ivec2 sz = e - o;
    uvec2 freebits[u_P];
    uvec2 mask[u_P];
    // seed: the centre, or the nearest non-edge pixel of the block (row-major first among equals)
    ivec2 cl = c - o;
    ivec2 seed = ivec2(-1);
    int best = 1 << 30;
    for (int y = 0; y < u_P; ++y) {
        uvec2 row = uvec2(0u);
        for (int x = 0; x < u_P; ++x) {
            ivec2 q = o + ivec2(x, y);
            bool inside = all(lessThan(q, e));
            if (inside && texelFetch(u_edges, min(q, u_full_size - 1), 0).r < 0.5) {
                row |= bit64(x);
                ivec2 d = ivec2(x, y) - cl;
                int dd = d.x * d.x + d.y * d.y;
                if (dd < best) { best = dd; seed = ivec2(x, y); }
            }
        }
        freebits[y] = row;
        mask[y] = uvec2(0u);
    }
    if (seed.x < 0) {
        o_block = center;
        return;
    }
    mask[seed.y] = bit64(seed.x);
    // grow the seed through free pixels, 4-connected, until nothing changes
    bool changed = true;
    for (int it = 0; it < u_P * u_P && changed; ++it) {
        changed = false;
        for (int y = 0; y < u_P; ++y) {
            uvec2 m = mask[y] | shl64(mask[y]) | shr64(mask[y]);
            if (y > 0) m |= mask[y - 1];
            if (y + 1 < u_P) m |= mask[y + 1];
            m &= freebits[y];
            if (m != mask[y]) { mask[y] = m; changed = true; }
        }
    }
    vec3 s = vec3(0.0);
    float count = 0.0;
    for (int y = 0; y < u_P; ++y)
        for (int x = 0; x < u_P; ++x) {
            float on = test64(mask[y], x) ? 1.0 : 0.0;
            s += on * decode_codes(texelFetch(u_color, min(o + ivec2(x, y), u_full_size - 1), 0).rgb);
            count += on;
        }
    o_block = vec4(srgb_encode(s / count), center.a);
#else
    o_block = center;
#endif
}
