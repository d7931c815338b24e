// Line stage, step 2 (issue 20; docs/lines.md; reference/lines.py thin): one subfield of the
// pixel-perfect thinning. A line block of subfield u_subfield (x % 2, y % 2) with exactly two
// line 4-neighbours, one horizontal and one vertical (an L-corner), is removed when the outer
// diagonal is no line block (else that block would be cut off) and its two other 4-neighbours
// lie in one region (else a gap would open between two regions); it then takes the colour of
// one of them when its own region is not theirs. No two blocks of a subfield are 8-neighbours,
// so removing them at once keeps the line 8-connected and the regions 4-connected.
// (Two subfields in one pass, the second reading its left and right neighbours' first-subfield
// decisions, was exact but cost more under llvmpipe, which runs every branch of a fragment:
// four evaluations of the rule a fragment against two passes of one; docs/lines.md.)
#include "common/line_state.glsl"
uniform sampler2D u_state;
uniform ivec2 u_subfield;
out vec4 o_state;

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 nb = textureSize(u_state, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_state = st;
    if (st.r < 0.5 || any(notEqual(b % 2, u_subfield))) return;
    // the four neighbours' states, each read once (line = r, region = a; outside: none)
    vec4 n[4];
    bool in4[4], ln[4];
    for (int s = 0; s < 4; ++s) {
        ivec2 q = b + N4[s];
        in4[s] = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, nb));
        n[s] = texelFetch(u_state, clamp(q, ivec2(0), nb - 1), 0);
        ln[s] = in4[s] && n[s].r > 0.5;
    }
    bool r = ln[0], l = ln[1], u = ln[2], d = ln[3];
    if (int(r) + int(l) + int(u) + int(d) != 2 || !((r || l) && (u || d))) return;
    int a = r ? 1 : 0;              // the sides opposite the horizontal / vertical neighbour
    int c = u ? 3 : 2;
    ivec2 diag = b + N4[a] + N4[c];
    bool dl = all(greaterThanEqual(diag, ivec2(0))) && all(lessThan(diag, nb)) &&
              texelFetch(u_state, diag, 0).r > 0.5;
    if (dl || !in4[a] || !in4[c]) return;
    float ka = n[a].a, kc = n[c].a;
    if (ka != kc) return;
    o_state = vec4(0.0, 0.0, ka == st.a ? -1.0 : float(a), st.a);
}
