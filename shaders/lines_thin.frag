// Line stage, step 2 (issue 20; docs/lines.md; reference/lines.py thin): two subfields of the
// pixel-perfect thinning in one pass, u_first then u_second (each (x % 2, y % 2)). A line
// block of a subfield with exactly two line 4-neighbours, one horizontal and one vertical (an
// L-corner), is removed when the outer diagonal is no line block (else that block would be cut
// off) and its two other 4-neighbours lie in one region (else a gap would open between two
// regions); it then takes the colour of one of them when its own region is not theirs. No two
// blocks of a subfield are 8-neighbours, so removing them at once keeps the line 8-connected
// and the regions 4-connected.
// Why two subfields fit one pass: the rule reads the line of a block's 4-neighbours and of one
// diagonal, and region keys (which never change). Of a second-subfield block's 8-neighbours,
// only its left and right neighbours belong to the first subfield (the pairs are (0,0)->(1,0)
// and (0,1)->(1,1)), so the state after the first subfield, where the second reads it, is the
// input's with those (at most two) blocks' own first-subfield decisions applied: exact, at most
// three evaluations of the rule per fragment, half the passes (llvmpipe pays a fixed cost per
// pass on the small block grid).
#include "common/line_state.glsl"
uniform sampler2D u_state;
uniform ivec2 u_first;
uniform ivec2 u_second;
out vec4 o_state;

ivec2 g_nb;
bool inside(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nb)); }
bool line0(ivec2 q) { return inside(q) && texelFetch(u_state, q, 0).r > 0.5; }
float key(ivec2 q) { return texelFetch(u_state, q, 0).a; }

// The rule on line block b (region kb) given the line of the blocks it reads (LINE): -2 kept,
// else the removed block's take (-1: its own region is its open sides', else the N4 side).
#define RULE(NAME, LINE) \
float NAME(ivec2 b, float kb) { \
    bool r = LINE(b + N4[0]), l = LINE(b + N4[1]), u = LINE(b + N4[2]), d = LINE(b + N4[3]); \
    if (int(r) + int(l) + int(u) + int(d) != 2 || !((r || l) && (u || d))) return -2.0; \
    int a = r ? 1 : 0; \
    ivec2 qa = b + (r ? N4[1] : N4[0]), qc = b + (u ? N4[3] : N4[2]); \
    if (LINE(qa + qc - b) || !inside(qa) || !inside(qc)) return -2.0; \
    float ka = key(qa), kc = key(qc); \
    if (ka != kc) return -2.0; \
    return ka == kb ? -1.0 : float(a); \
}

RULE(rule_first, line0)

bool in_first(ivec2 q) { return all(equal(q % 2, u_first)); }
// the line after the first subfield's removals
bool line1(ivec2 q) {
    if (!line0(q)) return false;
    return !in_first(q) || rule_first(q, key(q)) < -1.5;
}

RULE(rule_second, line1)

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    g_nb = textureSize(u_state, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_state = st;
    if (st.r < 0.5) return;
    float take = -2.0;
    if (in_first(b)) take = rule_first(b, st.a);
    else if (all(equal(b % 2, u_second))) take = rule_second(b, st.a);
    if (take > -1.5) o_state = vec4(0.0, 0.0, take, st.a);
}
