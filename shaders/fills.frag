// The fills of issue 20 before the dither (docs/lines.md; reference/fills.py hue_shift,
// flat_fill), two kinds of pass (passes/lines.py FillsPass):
// PREP: per block, the hue shift (HUE) and the colour index (INDEX) of common/fills_prep.glsl,
// where the line stage did not make them (no line stage, or an 'auto' palette fitted after it).
// FLAT_MIN > 0: the flat fill, both of its passes (FLAT_PASSES = 2) in one, on PREP's colours
// and indices. One pass: a covered, non-line block with fewer than FLAT_MIN 4-neighbours of its
// own region (not line) sharing its colour index takes the colour and index of the first such
// neighbour (order N4) whose index is the neighbours' majority; ties: the index nearest to the
// block's own in 8-bit codes (squared), then the first in N4. The second pass reads the first's
// result at the block and its 4 neighbours: the first pass is evaluated there (each from its
// own 4 neighbours), exact, and one pass of fixed cost instead of two.
#include "common/line_state.glsl"
#ifdef PREP
#include "common/fills_prep.glsl"
uniform sampler2D u_block;          // pixelated C, alpha = coverage
layout(location = 0) out vec4 o_color;
#ifdef INDEX
layout(location = 1) out vec4 o_index;
#endif

void main() {
    o_color = hue_shifted(texelFetch(u_block, ivec2(gl_FragCoord.xy), 0));
#ifdef INDEX
    o_index = packed_index(o_color.rgb);
#endif
}
#endif

#if FLAT_MIN > 0
uniform sampler2D u_block;          // PREP's colours
uniform sampler2D u_index;          // PREP's packed indices (r)
uniform sampler2D u_state;          // the line stage: r line, a region key
out vec4 o_color;

ivec2 g_nb;
ivec3 unpack(float v) { int k = int(v + 0.5); return ivec3(k >> 16, (k >> 8) & 255, k & 255); }
// a block the fill may read: inside, and (given its region) of region k and not line
bool usable(ivec2 q, float k) {
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, g_nb))) return false;
    vec4 sq = texelFetch(u_state, q, 0);
    return sq.a == k && sq.r < 0.5;
}
int dist2(ivec3 a, ivec3 b) { ivec3 d = a - b; return d.x * d.x + d.y * d.y + d.z * d.z; }

// One flat-fill pass at an eligible block q of region k, from the four neighbours' usability
// ok[s] and indices id[s] and q's own index me: the N4 side whose colour and index q takes,
// or -1 (kept).
int decide(bool ok[4], float id[4], float me) {
    int usable_n = 0, alike = 0;
    for (int s = 0; s < 4; ++s) {
        usable_n += int(ok[s]);
        alike += int(ok[s] && id[s] == me);
    }
    if (alike >= FLAT_MIN || usable_n == 0) return -1;
    ivec3 mi = unpack(me);
    int best = -1, bn = 0, bd = 0;
    for (int s = 0; s < 4; ++s) {
        if (!ok[s]) continue;
        int cnt = 0;
        for (int t = 0; t < 4; ++t) cnt += int(ok[t] && id[t] == id[s]);
        int dd = dist2(unpack(id[s]), mi);
        if (best < 0 || cnt > bn || (cnt == bn && dd < bd)) { best = s; bn = cnt; bd = dd; }
    }
    return best;
}

// the first pass at q (eligible, region k): the block whose colour and index q then has
ivec2 first_pass(ivec2 q, float k) {
    bool ok[4];
    float id[4];
    for (int s = 0; s < 4; ++s) {
        ivec2 r = q + N4[s];
        ok[s] = usable(r, k);
        id[s] = ok[s] ? texelFetch(u_index, r, 0).r : -1.0;
    }
    int s = decide(ok, id, texelFetch(u_index, q, 0).r);
    return s < 0 ? q : q + N4[s];
}

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    g_nb = textureSize(u_block, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_color = texelFetch(u_block, b, 0);
    if (st.a < 0.0 || st.r > 0.5) return;
    // the second pass on the first's results: each usable neighbour's first-pass source
    bool ok[4];
    float id[4];
    ivec2 src[4];
    for (int s = 0; s < 4; ++s) {
        ivec2 r = b + N4[s];
        ok[s] = usable(r, st.a);
        src[s] = ok[s] ? first_pass(r, st.a) : r;
        id[s] = ok[s] ? texelFetch(u_index, src[s], 0).r : -1.0;
    }
    ivec2 own = first_pass(b, st.a);
    int s = decide(ok, id, texelFetch(u_index, own, 0).r);
    o_color = texelFetch(u_block, s < 0 ? own : src[s], 0);
}
#endif
