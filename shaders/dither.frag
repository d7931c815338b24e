// Stage 9: ordered dither on the block grid (paper 3.3; eq. 9, 10, 11). The block colour is first
// quantised to 8-bit codes, so every decision is a function of codes: levels go through a
// 256-entry table (lo, hi, k, nearest) computed in float64 on the CPU, which makes the dither
// bit-exact against the reference. MODE_BAYER / MODE_NONE / MODE_PAPER; PALETTE for a palette.
#include "common/srgb.glsl"
#include "common/bayer.glsl"
uniform sampler2D u_block;      // pixelated C (sRGB), alpha = coverage
uniform sampler2D u_lut;        // 256 x 1: (lo, hi, k, nearest) per code, levels mode
uniform int u_dither_size;
#ifdef PALETTE
uniform sampler2D u_palette;    // n x 2: row 0 = sRGB, row 1 = linear
uniform int u_palette_size;
#endif
uniform float u_X;              // paper mode, step 8
uniform float u_strength;       // paper mode, step 9
out vec4 o_color;

const vec3 LUMA = vec3(0.299, 0.587, 0.114);   // eq. (9) weights (Rec. 601)

vec4 lut(float code) { return texelFetch(u_lut, ivec2(int(code), 0), 0); }

#ifdef PALETTE
vec3 pal_lin(int i) { return texelFetch(u_palette, ivec2(i, 1), 0).rgb; }
vec3 pal_srgb(int i) { return texelFetch(u_palette, ivec2(i, 0), 0).rgb; }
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
// The two palette colours bracketing lin: p1 nearest, p2 the partner whose segment passes nearest;
// returns (p1, p2) and the mix count k = floor(64 f + 0.5).
ivec3 palette_pair(vec3 lin) {
    int p1 = nearest_palette(lin);
    vec3 a = pal_lin(p1);
    int p2 = p1;
    float bd = 1e30, bf = 0.0;
    for (int i = 0; i < u_palette_size; ++i) {
        if (i == p1) continue;
        vec3 ab = pal_lin(i) - a;
        float len2 = wdist2(ab);
        if (len2 <= 0.0) continue;
        float f = clamp(dot((lin - a) * ab, LUMA) / len2, 0.0, 1.0);
        float d = wdist2(lin - (a + f * ab));
        if (d < bd) { bd = d; p2 = i; bf = f; }
    }
    return ivec3(p1, p2, int(floor(64.0 * bf + 0.5)));
}
#endif

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    vec4 src = texelFetch(u_block, b, 0);
    vec3 code = floor(clamp(src.rgb, 0.0, 1.0) * 255.0 + 0.5);
    int m = bayer_entry(b, u_dither_size);
    vec3 outc;
#if defined(MODE_PAPER)
    // steps 5-9: f = the eq. (9) luminance dithered to the levels; d = max(f, Color * X);
    // out = mix(Color, d, strength), then the nearest level / palette colour.
    vec3 Cs = code / 255.0;
    float ycode = floor(dot(Cs, LUMA) * 255.0 + 0.5);
    vec4 t = lut(ycode);
    float f = m <= int(t.z) ? t.y : t.x;
    vec3 d = max(vec3(f), Cs * u_X);
    vec3 mixed = mix(Cs, d, u_strength);
#ifdef PALETTE
    outc = pal_srgb(nearest_palette(srgb_decode(mixed)));
#else
    vec3 mc = floor(clamp(mixed, 0.0, 1.0) * 255.0 + 0.5);
    outc = vec3(lut(mc.r).w, lut(mc.g).w, lut(mc.b).w);
#endif
#elif defined(PALETTE)
    vec3 lin = srgb_decode(code / 255.0);
#ifdef MODE_NONE
    outc = pal_srgb(nearest_palette(lin));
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
    o_color = vec4(outc, src.a);
}
