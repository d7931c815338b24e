// Line stage, step 2 (issue 20; docs/lines.md; reference/lines.py thin / _removable): two
// subfields of the pixel-perfect thinning in one pass, u_first then u_second (each
// (x % 2, y % 2)). Two rules remove a line block of a subfield:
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
// a block shows: its own, or for a removed one the region of its take side (keys never
// change). No two blocks of a subfield are 8-neighbours, so removing them at once keeps the
// line 8-connected and the regions 4-connected.
// Why two subfields fit one pass: the rules read the state (line, class, take) of a block's 8
// neighbours, of the blocks two steps away along the axes (the same subfield as the block) and
// the keys of the blocks a take points to (which never change). Of a second-subfield block's
// 8-neighbours only its left and right neighbours belong to the first subfield (the pairs are
// (0,0)->(1,0) and (0,1)->(1,1)), so the state after the first subfield, where the second reads
// it, is the input's with those two blocks' own first-subfield decisions applied: exact, three
// evaluations of the rules per fragment at most, half the passes (llvmpipe pays a fixed cost
// per pass on the small block grid).
#include "common/line_state.glsl"
uniform sampler2D u_state;
uniform ivec2 u_first;
uniform ivec2 u_second;
out vec4 o_state;

ivec2 g_nb;
// while the second subfield's rule runs on g_b: its left / right neighbours after the first
bool g_second = false;
ivec2 g_b;
vec4 g_left, g_right;

bool inside(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nb)); }
vec4 state(ivec2 q) {
    if (g_second) {
        if (q == g_b + N4[0]) return g_right;
        if (q == g_b + N4[1]) return g_left;
    }
    return texelFetch(u_state, q, 0);
}
bool line_at(ivec2 q) { return inside(q) && state(q).r > 0.5; }
// the region block q (inside) shows
float shown(ivec2 q) {
    vec4 s = state(q);
    return s.b < -0.5 ? s.a : texelFetch(u_state, q + N4[int(s.b + 0.5)], 0).a;
}
// side s of b may lend its colour to b joining region r (no line, of r, its own colour)
bool lends(ivec2 b, int s, float r) {
    ivec2 q = b + N4[s];
    if (!inside(q)) return false;
    vec4 t = state(q);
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
    return state(b + N4[q]).g > 0.5 || !own_outer;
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

// the rules on line block b (state st): -2 kept, else the removed block's take (-1: its own
// region's colour, else the N4 side)
float rule(ivec2 b, vec4 st) {
    bool r = line_at(b + N4[0]), l = line_at(b + N4[1]), u = line_at(b + N4[2]),
         d = line_at(b + N4[3]);
    if (int(r) + int(l) + int(u) + int(d) == 2 && (r || l) && (u || d)) {
        int a = r ? 1 : 0;          // the sides opposite the horizontal / vertical neighbour
        int c = u ? 3 : 2;
        ivec2 qa = b + N4[a], qc = b + N4[c];
        if (!line_at(qa + qc - b) && inside(qa) && inside(qc)) {
            float ka = shown(qa);
            if (ka == shown(qc)) {
                if (ka == st.a) return -1.0;
                if (lends(b, a, ka)) return float(a);
                if (lends(b, c, ka)) return float(c);
            }
        }
    }
#ifdef TWO_WIDE
    bool own_outer = st.g > 0.5;
    if (!(run_of_two(b, own_outer, 0, r, l) || run_of_two(b, own_outer, 1, l, r)
          || run_of_two(b, own_outer, 2, u, d) || run_of_two(b, own_outer, 3, d, u)))
        return -2.0;
    float k = simple_into(b);
    if (k == -2.0) return -2.0;
    if (k == st.a) return -1.0;
    if (!r && lends(b, 0, k)) return 0.0;
    if (!l && lends(b, 1, k)) return 1.0;
    if (!u && lends(b, 2, k)) return 2.0;
    if (!d && lends(b, 3, k)) return 3.0;
#endif
    return -2.0;
}

// the state of line block q of the first subfield after it
vec4 after_first(ivec2 q) {
    if (!inside(q)) return vec4(0.0, 0.0, -1.0, -1.0);
    vec4 s = texelFetch(u_state, q, 0);
    if (s.r < 0.5) return s;
    float take = rule(q, s);
    return take > -1.5 ? vec4(0.0, 0.0, take, s.a) : s;
}

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    g_nb = textureSize(u_state, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_state = st;
    if (st.r < 0.5) return;
    float take = -2.0;
    if (all(equal(b % 2, u_first))) {
        take = rule(b, st);
    } else if (all(equal(b % 2, u_second))) {
        g_left = after_first(b + N4[1]);
        g_right = after_first(b + N4[0]);
        g_b = b;
        g_second = true;
        take = rule(b, st);
    }
    if (take > -1.5) o_state = vec4(0.0, 0.0, take, st.a);
}
