// Line stage, step 2 (issue 20; docs/lines.md; reference/lines.py thin): one subfield of the
// pixel-perfect thinning. A line block of subfield u_subfield (x % 2, y % 2) with exactly two
// line 4-neighbours, one horizontal and one vertical (an L-corner), is removed when the outer
// diagonal is no line block (else that block would be cut off) and its two other 4-neighbours
// lie in one region (else a gap would open between two regions); it then takes the colour of
// one of them when its own region is not theirs. No two blocks of a subfield are 8-neighbours,
// so removing them at once keeps the line 8-connected and the regions 4-connected.
#include "common/line_state.glsl"
uniform sampler2D u_state;
uniform ivec2 u_subfield;
out vec4 o_state;

ivec2 g_nb;
bool inside(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nb)); }
bool line_at(ivec2 q) { return inside(q) && texelFetch(u_state, q, 0).r > 0.5; }

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    g_nb = textureSize(u_state, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_state = st;
    if (st.r < 0.5 || any(notEqual(b % 2, u_subfield))) return;
    bool r = line_at(b + N4[0]), l = line_at(b + N4[1]), u = line_at(b + N4[2]),
         d = line_at(b + N4[3]);
    if (int(r) + int(l) + int(u) + int(d) != 2 || !((r || l) && (u || d))) return;
    int a = r ? 1 : 0;              // the sides opposite the horizontal / vertical neighbour
    int c = u ? 3 : 2;
    ivec2 qa = b + (r ? N4[1] : N4[0]), qc = b + (u ? N4[3] : N4[2]);
    if (line_at(qa + qc - b) || !inside(qa) || !inside(qc)) return;
    float ka = texelFetch(u_state, qa, 0).a, kc = texelFetch(u_state, qc, 0).a;
    if (ka != kc) return;
    o_state = vec4(0.0, 0.0, ka == st.a ? -1.0 : float(a), st.a);
}
