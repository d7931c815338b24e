// The fills of issue 20 before the dither (docs/lines.md; reference/fills.py hue_shift,
// flat_fill): HUE and FLAT_MIN > 0 each a pass of its own (passes/lines.py FillsPass):
// HUE: the ramps' hue shift of the covered blocks: (a, b) += strength * w * (cos h, sin h) in
// OKLab, w = (pivot - L) / pivot toward the shadow hue or (L - pivot) / (1 - pivot) toward the
// highlight hue, clamped to 0..1; L kept; clipped into sRGB.
// FLAT_MIN > 0: the flat fill: a covered, non-line block with fewer than FLAT_MIN 4-neighbours
// of its own region (not line) sharing its colour index takes the (shifted) colour of the first
// such neighbour (order N4) whose index is the neighbours' majority; ties: the index nearest to
// the block's own in 8-bit codes (squared), then the first in N4. The colour index is the
// dither's plain quantisation ('none', dither.frag): the nearest palette colour (LUMA-weighted
// linear distance) or each channel's nearest level (u_lut.w).
#include "common/line_state.glsl"
#include "common/srgb.glsl"
#include "common/oklab.glsl"
uniform sampler2D u_block;          // pixelated C, alpha = coverage
#ifdef HUE
uniform float u_strength;           // art.hue_shift * HUE_CHROMA
uniform float u_pivot;
uniform vec2 u_shadow_dir;          // (cos, sin) of the shadow hue
uniform vec2 u_highlight_dir;
#endif
#if FLAT_MIN > 0
uniform sampler2D u_state;          // the line stage: r line, a region key
uniform sampler2D u_lut;            // the dither's level table: w = the nearest level
#ifdef PALETTE
uniform sampler2D u_palette;        // n x 3: row 1 = linear
uniform int u_palette_size;
#endif
#endif
out vec4 o_color;

vec4 colour(ivec2 q) {
    vec4 c = texelFetch(u_block, q, 0);
#ifdef HUE
    if (c.a > 0.0) {
        vec3 lab = oklab(srgb_decode(c.rgb));
        float ws = clamp((u_pivot - lab.x) / u_pivot, 0.0, 1.0);
        float wh = clamp((lab.x - u_pivot) / (1.0 - u_pivot), 0.0, 1.0);
        lab.yz += u_strength * (ws * u_shadow_dir + wh * u_highlight_dir);
        c.rgb = srgb_encode(clamp(oklab_linear(lab), 0.0, 1.0));
    }
#endif
    return c;
}

#if FLAT_MIN > 0
const vec3 LUMA = vec3(0.299, 0.587, 0.114);
ivec3 index_of(vec3 c) {
    vec3 code = floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5);
#ifdef PALETTE
    vec3 lin = srgb_decode(code / 255.0);
    int best = 0;
    float bd = 1e30;
    for (int i = 0; i < u_palette_size; ++i) {
        vec3 d = lin - texelFetch(u_palette, ivec2(i, 1), 0).rgb;
        float dd = dot(d * d, LUMA);
        if (dd < bd) { bd = dd; best = i; }
    }
    return ivec3(texelFetch(u_palette, ivec2(best, 0), 0).rgb * 255.0 + 0.5);
#else
    vec3 lv = vec3(texelFetch(u_lut, ivec2(int(code.r), 0), 0).w,
                   texelFetch(u_lut, ivec2(int(code.g), 0), 0).w,
                   texelFetch(u_lut, ivec2(int(code.b), 0), 0).w);
    return ivec3(floor(lv * 255.0 + 0.5));
#endif
}
#endif

#if FLAT_MIN > 0
// one 4-neighbour of the flat fill: usable (same region, not line, inside), its colour, index
struct Nb { bool ok; vec4 col; ivec3 idx; };
Nb neighbour(ivec2 q, vec4 st, ivec2 nb) {
    Nb n = Nb(false, vec4(0.0), ivec3(-1));
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, nb))) return n;
    vec4 sq = texelFetch(u_state, q, 0);
    if (sq.a != st.a || sq.r > 0.5) return n;
    n.ok = true;
    n.col = colour(q);
    n.idx = index_of(n.col.rgb);
    return n;
}
int same(Nb a, ivec3 idx) { return a.ok && all(equal(a.idx, idx)) ? 1 : 0; }
int dist2(ivec3 a, ivec3 b) { ivec3 d = a - b; return d.x * d.x + d.y * d.y + d.z * d.z; }
// the better of candidate n (count cnt) and the best so far: more neighbours of its index,
// then the index nearer to the block's own (earlier N4 sides win ties: they come first)
void consider(Nb n, int cnt, ivec3 me, inout bool found, inout vec4 col, inout int bn,
              inout int bd) {
    if (!n.ok) return;
    int dd = dist2(n.idx, me);
    if (!found || cnt > bn || (cnt == bn && dd < bd)) {
        found = true; col = n.col; bn = cnt; bd = dd;
    }
}
#endif

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    vec4 own = colour(b);
    o_color = own;
#if FLAT_MIN > 0
    ivec2 nb = textureSize(u_block, 0);
    vec4 st = texelFetch(u_state, b, 0);
    if (st.a < 0.0 || st.r > 0.5) return;
    ivec3 me = index_of(own.rgb);
    Nb n0 = neighbour(b + N4[0], st, nb), n1 = neighbour(b + N4[1], st, nb),
       n2 = neighbour(b + N4[2], st, nb), n3 = neighbour(b + N4[3], st, nb);
    int usable = int(n0.ok) + int(n1.ok) + int(n2.ok) + int(n3.ok);
    int alike = same(n0, me) + same(n1, me) + same(n2, me) + same(n3, me);
    if (alike >= FLAT_MIN || usable == 0) return;
    bool found = false;
    vec4 col = own;
    int bn = 0, bd = 0;
    consider(n0, same(n0, n0.idx) + same(n1, n0.idx) + same(n2, n0.idx) + same(n3, n0.idx),
             me, found, col, bn, bd);
    consider(n1, same(n0, n1.idx) + same(n1, n1.idx) + same(n2, n1.idx) + same(n3, n1.idx),
             me, found, col, bn, bd);
    consider(n2, same(n0, n2.idx) + same(n1, n2.idx) + same(n2, n2.idx) + same(n3, n2.idx),
             me, found, col, bn, bd);
    consider(n3, same(n0, n3.idx) + same(n1, n3.idx) + same(n2, n3.idx) + same(n3, n3.idx),
             me, found, col, bn, bd);
    o_color = col;
#endif
}
