// Stage 9: ordered dither on the block grid (paper 3.3; eq. 9, 10, 11). The block colour is first
// quantised to 8-bit codes, so the decisions are functions of codes: levels go through a
// 256-entry table (lo, hi, k, nearest) computed in float64 on the CPU, which makes the dither
// bit-exact against the reference. MODE_BAYER / MODE_NONE / MODE_PAPER; PALETTE for a palette.
// Background blocks (coverage 0) keep the background colour: no pattern over empty space.
// THRESHOLD_MAP: the matrix entry of each block comes from u_thresholds (dither.anchor 'block' or
// 'surface', dither_anchor.frag); PAIR_RULE: palette rule 'pair' (common/palette_pair.glsl);
// HIGHLIGHT: blocks flagged in u_edge_class.g (convex creases) are moved towards white by
// u_highlight and quantised without dither.
#include "common/srgb.glsl"
#include "common/bayer.glsl"
uniform sampler2D u_block;      // pixelated C (sRGB), alpha = coverage
uniform sampler2D u_lut;        // 256 x 1: (lo, hi, k, nearest) per code, levels mode
uniform int u_levels;
#ifdef PALETTE
uniform sampler2D u_palette;    // n x 3: row 0 = sRGB, row 1 = linear, row 2 = OKLab
uniform int u_palette_size;
#endif
#ifdef THRESHOLD_MAP
uniform sampler2D u_thresholds; // per block: the matrix entry 1..64
#endif
#ifdef HIGHLIGHT
uniform sampler2D u_edge_class; // per block: r = outline, g = convex-crease highlight
uniform float u_highlight;
#endif
#ifdef OBJECT_DITHER
#include "common/objects.glsl"
#endif
uniform float u_X;              // paper mode, step 8
uniform float u_strength;       // paper mode, step 9
out vec4 o_color;

const vec3 LUMA = vec3(0.299, 0.587, 0.114);   // eq. (9) weights (Rec. 601)

vec4 lut(float code) { return texelFetch(u_lut, ivec2(int(code), 0), 0); }

#ifdef PALETTE
vec3 pal_lin(int i) { return texelFetch(u_palette, ivec2(i, 1), 0).rgb; }
vec3 pal_srgb(int i) { return texelFetch(u_palette, ivec2(i, 0), 0).rgb; }
vec3 pal_ok(int i) { return texelFetch(u_palette, ivec2(i, 2), 0).rgb; }
float wdist2(vec3 d) { return dot(d * d, LUMA); }
int nearest_palette(vec3 lin) {
    int best = 0;
    float bd = 1e30;
    for (int i = 0; i < u_palette_size; ++i) {
        float d = wdist2(lin - pal_lin(i));
        if (d < bd) { bd = d; best = i; }
    }
    return best;
}
// p1 = the nearest palette colour, p2 = the partner whose segment passes nearest (segments within
// 1e-6 of the nearest tie: the shortest, then the lowest index), k = floor(64 f + 0.5).
ivec3 palette_pair(vec3 lin) {
    int p1 = nearest_palette(lin);
    vec3 a = pal_lin(p1);
    float bd = 1e30;
    for (int i = 0; i < u_palette_size; ++i) {
        vec3 ab = pal_lin(i) - a;
        float len2 = wdist2(ab);
        if (i == p1 || len2 <= 0.0) continue;
        float f = clamp(dot((lin - a) * ab, LUMA) / len2, 0.0, 1.0);
        bd = min(bd, wdist2(lin - (a + f * ab)));
    }
    int p2 = p1;
    float blen = 1e30, bf = 0.0;
    for (int i = 0; i < u_palette_size; ++i) {
        vec3 ab = pal_lin(i) - a;
        float len2 = wdist2(ab);
        if (i == p1 || len2 <= 0.0) continue;
        float f = clamp(dot((lin - a) * ab, LUMA) / len2, 0.0, 1.0);
        float d = wdist2(lin - (a + f * ab));
        if (d <= bd + 1e-6 && len2 < blen) { blen = len2; p2 = i; bf = f; }
    }
    return ivec3(p1, p2, int(floor(64.0 * bf + 0.5)));
}
#ifdef PAIR_RULE
#include "common/oklab.glsl"
#include "common/palette_pair.glsl"
#endif
#endif

// The level nearest to an sRGB value in linear light (upper only where f > 0.5).
float nearest_level(float v) {
    float n = float(u_levels - 1);
    v = clamp(v, 0.0, 1.0);
    float j = clamp(floor(v * n), 0.0, n - 1.0);
    float lo = j / n, hi = (j + 1.0) / n;
    float dlo = srgb_decode(vec3(lo)).r, dhi = srgb_decode(vec3(hi)).r;
    float f = (srgb_decode(vec3(v)).r - dlo) / (dhi - dlo);
    return f > 0.5 ? hi : lo;
}

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    vec4 src = texelFetch(u_block, b, 0);
    vec3 code = floor(clamp(src.rgb, 0.0, 1.0) * 255.0 + 0.5);
#ifdef THRESHOLD_MAP
    int m = int(texelFetch(u_thresholds, b, 0).r + 0.5);
#else
    int m = bayer_entry(b);
#endif
    vec3 outc;
#if defined(MODE_PAPER)
    // steps 5-9: f = the eq. (9) luminance (a code, integer arithmetic) dithered to the levels;
    // d = max(f, Color * X); out = mix(Color, d, strength); then the nearest level / colour.
    ivec3 qi = ivec3(code);
    float ycode = float((299 * qi.r + 587 * qi.g + 114 * qi.b + 500) / 1000);
    vec4 t = lut(ycode);
    float f = m <= int(t.z) ? t.y : t.x;
    vec3 Cs = code / 255.0;
    vec3 d = max(vec3(f), Cs * u_X);
    vec3 mixed = (1.0 - u_strength) * Cs + u_strength * d;
#ifdef PALETTE
    outc = pal_srgb(nearest_palette(srgb_decode(clamp(mixed, 0.0, 1.0))));
#else
    outc = vec3(nearest_level(mixed.r), nearest_level(mixed.g), nearest_level(mixed.b));
#endif
#elif defined(PALETTE)
    vec3 lin = srgb_decode(code / 255.0);
#ifdef MODE_NONE
    outc = pal_srgb(nearest_palette(lin));
#elif defined(PAIR_RULE)
    ivec3 pp = palette_pair_rule(code, lin);
    outc = pal_srgb(m <= pp.z ? pp.y : pp.x);
#else
    ivec3 pp = palette_pair(lin);
    outc = pal_srgb(m <= pp.z ? pp.y : pp.x);
#endif
#else
    vec4 r = lut(code.r), g = lut(code.g), bl = lut(code.b);
#ifdef MODE_NONE
    outc = vec3(r.w, g.w, bl.w);
#else
    outc = vec3(m <= int(r.z) ? r.y : r.x, m <= int(g.z) ? g.y : g.x, m <= int(bl.z) ? bl.y : bl.x);
#endif
#endif
#ifdef OBJECT_DITHER
    // an object with dither off (docs/objects.md): the nearest level / palette colour ('none')
    if (object_flags(block_object(b)).w < 0.5) {
#ifdef PALETTE
        outc = pal_srgb(nearest_palette(srgb_decode(code / 255.0)));
#else
        outc = vec3(lut(code.r).w, lut(code.g).w, lut(code.b).w);
#endif
    }
#endif
#ifdef HIGHLIGHT
    if (texelFetch(u_edge_class, b, 0).g > 0.5) {
        // towards white in linear light, as an 8-bit code, then the nearest level / colour
        vec3 hl = vec3(1.0) - (vec3(1.0) - srgb_decode(code / 255.0)) * (1.0 - u_highlight);
        vec3 hcode = floor(srgb_encode(hl) * 255.0 + 0.5);
#ifdef PALETTE
        outc = pal_srgb(nearest_palette(srgb_decode(hcode / 255.0)));
#else
        outc = vec3(lut(hcode.r).w, lut(hcode.g).w, lut(hcode.b).w);
#endif
    }
#endif
    // exact codes (a level such as 127.5 / 255 rounds half up, as the reference's codes do)
    outc = floor(outc * 255.0 + 0.5) / 255.0;
    o_color = vec4(src.a > 0.0 ? outc : src.rgb, src.a);
}
