// The fills' per-block preparation (issue 20; docs/lines.md; reference/fills.py hue_shift,
// flat_fill's indices), run by the line stage's first pass (lines_init.frag) or, without the
// line stage or with an 'auto' palette fitted after it, by fills.frag PREP:
// HUE: the ramps' hue shift of a covered block: (a, b) += strength * w * (cos h, sin h) in
// OKLab, w = (pivot - L) / pivot toward the shadow hue or (L - pivot) / (1 - pivot) toward the
// highlight hue, clamped to 0..1; L kept; clipped into sRGB.
// INDEX: the colour index of a colour, the dither's plain quantisation ('none', dither.frag):
// the nearest palette colour (LUMA-weighted linear distance) or each channel's nearest level
// (u_lut.w), packed r * 65536 + g * 256 + b (8-bit codes: exact in a float).
#include "common/srgb.glsl"
#include "common/oklab.glsl"
#ifdef HUE
uniform float u_strength;           // art.hue_shift * HUE_CHROMA
uniform float u_pivot;
uniform vec2 u_shadow_dir;          // (cos, sin) of the shadow hue
uniform vec2 u_highlight_dir;
#endif
#ifdef INDEX
uniform sampler2D u_lut;            // the dither's level table: w = the nearest level
#ifdef PALETTE
uniform sampler2D u_palette;        // n x 3: row 1 = linear
uniform int u_palette_size;
#endif
#endif

vec4 hue_shifted(vec4 c) {
#ifdef HUE
    if (c.a > 0.0) {
        vec3 lab = oklab(srgb_decode(c.rgb));
        float ws = clamp((u_pivot - lab.x) / u_pivot, 0.0, 1.0);
        float wh = clamp((lab.x - u_pivot) / (1.0 - u_pivot), 0.0, 1.0);
        lab.yz += u_strength * (ws * u_shadow_dir + wh * u_highlight_dir);
        c.rgb = srgb_encode(clamp(oklab_linear(lab), 0.0, 1.0));
    }
#endif
    return c;
}

#ifdef INDEX
const vec3 LUMA = vec3(0.299, 0.587, 0.114);
ivec3 index_of(vec3 c) {
    vec3 code = floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5);
#ifdef PALETTE
    vec3 lin = srgb_decode(code / 255.0);
    int best = 0;
    float bd = 1e30;
    for (int i = 0; i < u_palette_size; ++i) {
        vec3 d = lin - texelFetch(u_palette, ivec2(i, 1), 0).rgb;
        float dd = dot(d * d, LUMA);
        if (dd < bd) { bd = dd; best = i; }
    }
    return ivec3(texelFetch(u_palette, ivec2(best, 0), 0).rgb * 255.0 + 0.5);
#else
    vec3 lv = vec3(texelFetch(u_lut, ivec2(int(code.r), 0), 0).w,
                   texelFetch(u_lut, ivec2(int(code.g), 0), 0).w,
                   texelFetch(u_lut, ivec2(int(code.b), 0), 0).w);
    return ivec3(floor(lv * 255.0 + 0.5));
#endif
}
vec4 packed_index(vec3 c) {
    ivec3 i = index_of(c);
    return vec4(float(i.r * 65536 + i.g * 256 + i.b), 0.0, 0.0, 1.0);
}
#endif
