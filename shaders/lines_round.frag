// Line stage, step 2 (issue 20; docs/lines.md; reference/lines.py thin): one round of the
// pixel-perfect thinning, its four 2 x 2 subfields (0,0), (1,0), (0,1), (1,1) in one pass.
// In each subfield, a line block with exactly two line 4-neighbours, one horizontal and one
// vertical (an L-corner), is removed when its outer diagonal is no line block (else that block
// would be cut off) and its two other 4-neighbours lie in one region (else a gap would open
// between two regions); it then takes the colour of one of them when its own region is not
// theirs. No two blocks of a subfield are 8-neighbours, so removing them at once keeps the line
// 8-connected and the regions 4-connected.
// One pass: a block's state after the round depends on its 3x3 neighbourhood after the
// subfields before its own, and so on: the round is replayed on the 9 x 9 window around the
// block (subfield k updates the blocks within 3 - k of the centre), which gives exactly the
// sequential result of four passes.
#include "common/line_state.glsl"
uniform sampler2D u_state;
out vec4 o_state;

const int R = 4;
const int W = 2 * R + 1;
const float OUTSIDE = -1.0e9;   // region key of a block outside the grid
bool g_line[W * W];
float g_key[W * W];

int at(ivec2 d) { return (d.y + R) * W + (d.x + R); }

// the N4 side a removed block at window offset d takes (-1: its own), or -2: not removable
int removal(ivec2 d) {
    bool nb[4];
    int count = 0;
    for (int s = 0; s < 4; ++s) {
        nb[s] = g_line[at(d + N4[s])];
        count += nb[s] ? 1 : 0;
    }
    if (count != 2 || !((nb[0] || nb[1]) && (nb[2] || nb[3]))) return -2;
    int a = nb[0] ? 1 : 0;      // the sides opposite the horizontal / vertical neighbour
    int c = nb[2] ? 3 : 2;
    if (g_line[at(d + N4[a] + N4[c])]) return -2;
    float ka = g_key[at(d + N4[a])], kc = g_key[at(d + N4[c])];
    if (ka == OUTSIDE || kc == OUTSIDE || ka != kc) return -2;
    return ka == g_key[at(d)] ? -1 : a;
}

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 nb = textureSize(u_state, 0);
    vec4 st = texelFetch(u_state, b, 0);
    o_state = st;
    if (st.r < 0.5) return;
    for (int j = -R; j <= R; ++j)
        for (int i = -R; i <= R; ++i) {
            ivec2 q = b + ivec2(i, j);
            bool inside = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, nb));
            vec4 s = inside ? texelFetch(u_state, q, 0) : vec4(0.0, 0.0, -1.0, OUTSIDE);
            g_line[at(ivec2(i, j))] = s.r > 0.5;
            g_key[at(ivec2(i, j))] = s.a;
        }
    const ivec2 SUB[4] = ivec2[4](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 1));
    for (int k = 0; k < 4; ++k) {
        int r = 3 - k;
        for (int j = -r; j <= r; ++j)
            for (int i = -r; i <= r; ++i) {
                ivec2 d = ivec2(i, j);
                ivec2 q = b + d;
                if (!g_line[at(d)] || any(notEqual(q % 2, SUB[k]))) continue;   // q >= 0 where a line is
                int side = removal(d);
                if (side == -2) continue;
                g_line[at(d)] = false;
                if (i == 0 && j == 0) o_state = vec4(0.0, 0.0, float(side), st.a);
            }
    }
}
