// Flat fills (issue 20; docs/lines.md; reference/fills.py flat_fill), before the dither: a
// covered, non-line block with fewer than FLAT_MIN 4-neighbours of its own region (not line)
// sharing its colour index (u_index: the plain quantisation) takes the pixelated colour of
// the first such neighbour (order N4) whose index is the neighbours' majority; ties: the index
// nearest to the block's own in 8-bit codes (squared), then the first in N4.
#include "common/line_state.glsl"
uniform sampler2D u_block;      // pixelated C
uniform sampler2D u_index;      // the plain quantisation of u_block (8-bit codes)
uniform sampler2D u_state;      // the line stage's state: r line, a region key
out vec4 o_color;
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 nb = textureSize(u_block, 0);
    vec4 own = texelFetch(u_block, b, 0);
    o_color = own;
    vec4 st = texelFetch(u_state, b, 0);
    if (st.a < 0.0 || st.r > 0.5) return;
    ivec3 me = ivec3(texelFetch(u_index, b, 0).rgb * 255.0 + 0.5);
    bool ok[4];
    ivec3 idx[4];
    int n = 0, same = 0;
    for (int s = 0; s < 4; ++s) {
        ivec2 q = b + N4[s];
        ok[s] = false;
        idx[s] = ivec3(-1);
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, nb))) continue;
        vec4 sq = texelFetch(u_state, q, 0);
        if (sq.a != st.a || sq.r > 0.5) continue;
        ok[s] = true;
        idx[s] = ivec3(texelFetch(u_index, q, 0).rgb * 255.0 + 0.5);
        n += 1;
        same += all(equal(idx[s], me)) ? 1 : 0;
    }
    if (same >= FLAT_MIN || n == 0) return;
    int best = -1, bn = 0, bd = 0;
    for (int s = 0; s < 4; ++s) {
        if (!ok[s]) continue;
        int cnt = 0;
        for (int t = 0; t < 4; ++t) cnt += ok[t] && all(equal(idx[t], idx[s])) ? 1 : 0;
        ivec3 d = idx[s] - me;
        int dd = d.x * d.x + d.y * d.y + d.z * d.z;
        if (best < 0 || cnt > bn || (cnt == bn && dd < bd)) { best = s; bn = cnt; bd = dd; }
    }
    o_color = texelFetch(u_block, b + N4[best], 0);
}
