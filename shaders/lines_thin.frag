// Line stage, step 2 (issue 20; docs/lines.md; reference/lines.py thin / _removable): one
// subfield of the pixel-perfect thinning. Two rules remove a line block of subfield u_subfield
// (x % 2, y % 2):
// - the L-corner rule: exactly two line 4-neighbours, one horizontal and one vertical; the
//   outer diagonal no line block (else it would be cut off); the two other 4-neighbours showing
//   one region (else a gap would open between two regions);
// - with TWO_WIDE, the two-wide rule: the block lies in a run exactly two line blocks across
//   (horizontally or vertically), the other block of the same class or outer where this one is
//   inner, and it is a simple point: its non-line 4-neighbours all exist and show one region
//   R, it has at least two line 8-neighbours, and Yokoi's 8-connectivity number with
//   "non-line block showing R" as the background is 1.
// A removed block takes the colour of one of its open sides when its own region is not the
// one it joins: a side of that region showing its own colour (else the block stays). The region
// a block shows: its own, or for a removed one the region of its take side. No two blocks of a
// subfield are 8-neighbours, so removing them at once keeps the line 8-connected and the
// regions 4-connected.
#include "common/line_state.glsl"
uniform sampler2D u_state;
uniform ivec2 u_subfield;
out vec4 o_state;

ivec2 g_nb;
bool inside(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nb)); }
bool line_at(ivec2 q) { return inside(q) && texelFetch(u_state, q, 0).r > 0.5; }
// the region block q (inside) shows
float shown(ivec2 q) {
    vec4 s = texelFetch(u_state, q, 0);
    return s.b < -0.5 ? s.a : texelFetch(u_state, q + N4[int(s.b + 0.5)], 0).a;
}
// side s of b may lend its colour to b joining region r (no line, of r, its own colour)
bool lends(ivec2 b, int s, float r) {
    ivec2 q = b + N4[s];
    if (!inside(q)) return false;
    vec4 t = texelFetch(u_state, q, 0);
    return t.r < 0.5 && t.a == r && t.b < -0.5;
}

#ifdef TWO_WIDE
// E, NE, N, NW, W, SW, S, SE (N = the previous texel row), reference/lines.py RING
const ivec2 RING[8] = ivec2[8](ivec2(1, 0), ivec2(1, -1), ivec2(0, -1), ivec2(-1, -1),
                               ivec2(-1, 0), ivec2(-1, 1), ivec2(0, 1), ivec2(1, 1));

// the run across: the block on side q is line of an allowed class, the ones beyond it and on
// the other side are not
bool run_of_two(ivec2 b, bool own_outer, int q, bool nq, bool no) {
    if (!nq || no || line_at(b + 2 * N4[q])) return false;
    return texelFetch(u_state, b + N4[q], 0).g > 0.5 || !own_outer;
}

// R (the region key) when the block is a simple point joining R, else -2
float simple_into(ivec2 b) {
    float r = -2.0;
    for (int s = 0; s < 4; ++s) {
        ivec2 q = b + N4[s];
        if (!inside(q)) return -2.0;
        if (line_at(q)) continue;
        float k = shown(q);
        if (r != -2.0 && k != r) return -2.0;
        r = k;
    }
    if (r == -2.0) return -2.0;
    int xb = 0;                     // bit i: ring block i is a non-line block showing R
    int lines8 = 0;
    for (int i = 0; i < 8; ++i) {
        ivec2 q = b + RING[i];
        bool l = line_at(q);
        lines8 += int(l);
        if (inside(q) && !l && shown(q) == r) xb |= 1 << i;
    }
    int yokoi = 0;                  // (bits, not a local array: those are slow on llvmpipe)
    for (int k = 0; k < 8; k += 2) {
        int rot = (xb >> k) | (xb << (8 - k));
        yokoi += int((rot & 1) != 0 && (rot & 6) != 6);
    }
    return yokoi == 1 && lines8 >= 2 ? r : -2.0;
}
#endif

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    g_nb = textureSize(u_state, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_state = st;
    if (st.r < 0.5 || any(notEqual(b % 2, u_subfield))) return;
    bool r = line_at(b + N4[0]), l = line_at(b + N4[1]), u = line_at(b + N4[2]),
         d = line_at(b + N4[3]);
    if (int(r) + int(l) + int(u) + int(d) == 2 && (r || l) && (u || d)) {
        int a = r ? 1 : 0;          // the sides opposite the horizontal / vertical neighbour
        int c = u ? 3 : 2;
        ivec2 qa = b + N4[a], qc = b + N4[c];
        if (!line_at(qa + qc - b) && inside(qa) && inside(qc)) {
            float ka = shown(qa);
            if (ka == shown(qc)) {
                int side = ka == st.a ? -1 : (lends(b, a, ka) ? a : (lends(b, c, ka) ? c : -2));
                if (side != -2) {
                    o_state = vec4(0.0, 0.0, float(side), st.a);
                    return;
                }
            }
        }
    }
#ifdef TWO_WIDE
    bool own_outer = st.g > 0.5;
    if (!(run_of_two(b, own_outer, 0, r, l) || run_of_two(b, own_outer, 1, l, r)
          || run_of_two(b, own_outer, 2, u, d) || run_of_two(b, own_outer, 3, d, u))) return;
    float k = simple_into(b);
    if (k == -2.0) return;
    int side = -1;
    if (k != st.a) {
        side = !r && lends(b, 0, k) ? 0 : (!l && lends(b, 1, k) ? 1 :
               (!u && lends(b, 2, k) ? 2 : (!d && lends(b, 3, k) ? 3 : -2)));
        if (side == -2) return;
    }
    o_state = vec4(0.0, 0.0, float(side), st.a);
#endif
}
