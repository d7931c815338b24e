// Stage 9, palette rule 'pair' (docs/algorithm.md): among the PAIR_K palette colours nearest to
// C (OKLab, chroma weighted 1 + hue_penalty), the single colour or the pair whose dithered mix
// (k / 64 of the second colour, k from the eq. (9)-weighted linear projection) is nearest to C
// in OKLab, plus a penalty on the pair's spread: t (1 - t) (0.05 dL^2 + hue_penalty dab^2).
// A block whose code is a palette colour outputs it. Needs pal_srgb/pal_lin/pal_ok, wdist2,
// LUMA, u_palette_size and oklab() defined before the include.
uniform float u_hue_penalty;
const float PAIR_L_PENALTY = 0.05;

// (p1, p2, k): output p2 where Mr[R] <= k, else p1.
ivec3 palette_pair_rule(vec3 code, vec3 lin) {
    vec3 okc = oklab(lin);
    int ci[PAIR_K];
    float cd[PAIR_K];
    for (int a = 0; a < PAIR_K; ++a) { ci[a] = -1; cd[a] = 1e30; }
    int exact = -1;
    float cw = 1.0 + u_hue_penalty;
    for (int i = 0; i < u_palette_size; ++i) {
        vec3 d = okc - pal_ok(i);
        float sel = d.x * d.x + cw * dot(d.yz, d.yz);
        if (exact < 0 && all(equal(floor(pal_srgb(i) * 255.0 + 0.5), code))) exact = i;
        if (sel < cd[PAIR_K - 1]) {           // insertion, earlier index first among equals
            cd[PAIR_K - 1] = sel;
            ci[PAIR_K - 1] = i;
            for (int a = PAIR_K - 1; a > 0; --a) {
                if (cd[a] < cd[a - 1]) {
                    float td = cd[a]; cd[a] = cd[a - 1]; cd[a - 1] = td;
                    int ti = ci[a]; ci[a] = ci[a - 1]; ci[a - 1] = ti;
                }
            }
        }
    }
    if (exact >= 0) return ivec3(exact, exact, 0);
    float best = 1e30;
    ivec3 r = ivec3(ci[0], ci[0], 0);
    for (int a = 0; a < PAIR_K; ++a) {
        if (ci[a] < 0) continue;
        vec3 d = okc - pal_ok(ci[a]);
        float c = dot(d, d);
        if (c < best) { best = c; r = ivec3(ci[a], ci[a], 0); }
    }
    for (int a = 0; a < PAIR_K - 1; ++a) {
        for (int b = a + 1; b < PAIR_K; ++b) {
            if (ci[b] < 0) continue;
            vec3 la = pal_lin(ci[a]);
            vec3 v = pal_lin(ci[b]) - la;
            float vv = wdist2(v);
            if (vv <= 0.0) continue;
            float t = clamp(dot((lin - la) * v, LUMA) / vv, 0.0, 1.0);
            float k = floor(64.0 * t + 0.5);
            float tq = k / 64.0;
            vec3 dd = pal_ok(ci[b]) - pal_ok(ci[a]);
            float spread = tq * (1.0 - tq) * (PAIR_L_PENALTY * dd.x * dd.x
                                              + u_hue_penalty * dot(dd.yz, dd.yz));
            if (spread >= best) continue;      // cannot win (cost >= spread): skip the roots
            vec3 e = okc - oklab(la + tq * v);
            float c = dot(e, e) + spread;
            if (c < best) { best = c; r = ivec3(ci[a], ci[b], int(k)); }
        }
    }
    return r;
}
