// Stage 1: lighting (paper 3.1), deferred: one fragment per G-buffer sample.
//   eq. (1)  Ld = sqrt(N) * kd * (I / r^2) * cos(theta)
//   eq. (3)  H  = (l + v) / |l + v|
//   eq. (2)  Ls = M * Ks * Ip * cos(alpha)^beta
//   3.1.4    lit = ambient * kd + sum_i (Ld_i + Ls_i)
// Options (docs/toon.md), compiled in only when on, so the paper's chain runs the code above:
//   TOON_BANDS n   (T1)  cos(theta) of eq. 1 -> (1 / (n-1)) sum_k step_s(t_k, cos(theta))
//   RIM            (T2)  lit += rim * rim_color * (1 - max(n.v, 0))^rim_power
// Then stage 2: the display image C = the 8-bit codes of srgb_encode(clamp(lit)), and gray =
// the mean of its codes.
#include "common/srgb.glsl"
#include "common/pixel.glsl"

uniform sampler2D u_albedo;     // sRGB codes of kd
uniform sampler2D u_normal_depth;
#ifdef TEXEL_POSITION
uniform sampler2D u_texel_position;   // surface texels: the texel centre's view position
uniform sampler2D u_texel_normal;     // and its normal (the G-buffer's is the pixel's)
#endif
uniform vec2 u_full_size;       // W, H of the full-resolution frame
uniform vec2 u_grid;            // sample pixel = frag * u_grid.x + u_grid.y (block path: P, P//2)
uniform vec2 u_half_extent;     // tan(fov/2) * (aspect, 1) (perspective) or half width/height
uniform vec2 u_pixel_offset;    // a snapped camera's lens shift, whole pixels (Camera.pixel_offset)
uniform bool u_ortho;
uniform vec3 u_background;      // sRGB
uniform float u_r2_min;         // (1e-3 * scene radius)^2: r = 0 stays finite
uniform float u_beta;
uniform float u_ambient;
#ifdef TOON_BANDS
uniform float u_toon_t[TOON_BANDS - 1];  // the band edges t_k in cos(theta), ascending
#endif
#if defined(TOON_BANDS) || defined(OBJECT_TOON)
const float TOON_SOFT_MIN = 1e-4;          // a softness below it is a hard step (toon())
uniform float u_toon_soft;               // s: width of each edge's smoothstep (0 = a hard step)
#endif
#ifdef OBJECT_TOON
// per-object toon bands (docs/objects.md): the pixel's object's band count from the object table
#include "common/objects.glsl"
int g_bands;                             // -1: the chain's; 0: off; n: n bands at k / n
#endif
#ifdef RIM
uniform vec3 u_rim;                      // rim * linear rim_color
uniform float u_rim_power;
#endif
// HALF_LAMBERT (lighting.half_lambert) and ALPHA_VIEW (cos(alpha) = v.H, the paper's text, instead
// of n.H) are compile-time: llvmpipe evaluates both sides of a select in every light.

layout(std140) uniform Lights {
    vec4 u_light[2 * MAX_LIGHTS];         // [2i] = (view-space position, I_i), [2i+1].x = Ip_i
};

layout(location = 0) out vec4 o_color;   // C: 8-bit sRGB codes (RGBA8), alpha = coverage
layout(location = 1) out vec4 o_gray;    // the mean of C's codes (0..255)
#ifdef WRITE_LIT
layout(location = 2) out vec4 o_lit;     // linear radiance, alpha = coverage
#endif

// cos(alpha)^beta for unit a (n or v) and H. A high beta magnifies the float32 rounding of a.H
// beta-fold near a.H = 1; there 1 - cos = d = |a - H|^2 / 2 is computed without cancellation and
// ln(1 - d) by its series, so the power keeps ~1e-6 relative accuracy even at beta = 1024.
// pow(x, y) is undefined for x = 0, y <= 0 (GLSL 8.2): 0^0 = 1 and 0^(beta > 0) = 0 here.
#ifdef SPEC_POW_INT
// An integer beta (1..64, compile-time) by squaring: no log, no exp, at most 12 multiplies per
// light. cos = 1 - |a - H|^2 / 2 (no cancellation in the difference) carries only the rounding
// of 1 - d (relative 6e-8), which the power multiplies by beta. Measured against the float64
// reference (8 lights, Ks 10, Ip 100): 3.7e-6 at beta 32, 5.6e-6 at 64, where the exp/log path
// below gives 7.3e-6 and 1.5e-5 (tests/test_knobs.py).
float spec_power(vec3 a, vec3 H) {
    vec3 dv = a - H;
    float c = max(1.0 - 0.5 * dot(dv, dv), 0.0);
    float r = 1.0;
    for (int i = 0; i < 7; ++i) {          // the bits of beta; folded at compile time
        if (((SPEC_POW_INT >> i) & 1) != 0) r *= c;
        c *= c;
    }
    return r;
}
#else
float spec_power(vec3 a, vec3 H) {
    vec3 dv = a - H;
    float d = 0.5 * dot(dv, dv);
    float c = dot(a, H);
    float ln_series = -(d + d * d * (0.5 + d * (1.0 / 3.0 + d * (0.25 + d * 0.2))));
    float ln_c = d < 0.0625 ? ln_series : log(max(c, 1e-30));
    float s = exp(u_beta * ln_c);
    return u_beta == 0.0 ? 1.0 : (c > 0.0 ? s : 0.0);
}
#endif

#ifdef TOON_BANDS
// (T1): the band of c. GLSL's smoothstep(e0, e1, x) is undefined for e0 >= e1 (8.3): s below
// TOON_SOFT_MIN (0 included) is a step, c >= t_k counting as above the edge; a tinier s would give
// t - s/2 == t + s/2 in float32.
float toon(float c) {
    float b = 0.0;
    for (int k = 0; k < TOON_BANDS - 1; ++k) {
        float t = u_toon_t[k];
        b += u_toon_soft >= TOON_SOFT_MIN ? smoothstep(t - 0.5 * u_toon_soft, t + 0.5 * u_toon_soft, c)
                               : step(t, c);
    }
    return b / float(TOON_BANDS - 1);
}
#endif

#ifdef OBJECT_TOON
// (T1) with the n - 1 evenly spaced edges t_k = k / n (an object's own band count)
float toon_even(float c, int n) {
    float b = 0.0;
    for (int k = 1; k < MAX_TOON_BANDS; ++k) {
        float t = float(k) / float(n);
        float e = u_toon_soft >= TOON_SOFT_MIN ? smoothstep(t - 0.5 * u_toon_soft, t + 0.5 * u_toon_soft, c)
                                    : step(t, c);
        b += k < n ? e : 0.0;
    }
    return b / float(n - 1);
}
#endif

vec3 shade(vec3 kd, vec3 n, vec3 p, vec3 v) {
    vec3 L = u_ambient * kd;
    for (int i = 0; i < LIGHT_COUNT; ++i) {   // compile-time count: llvmpipe unrolls it
        vec4 a = u_light[2 * i];
        float Ip = u_light[2 * i + 1].x;       // M Ks Ip_i
        vec3 l = a.xyz - p;
        float rr = dot(l, l);
        float r = sqrt(rr);
        // normalize(0) is undefined (8.5); within the clamp radius the light is at the surface
        vec3 lh = rr > u_r2_min ? l / r : n;
        float ndl = dot(n, lh);
#ifdef HALF_LAMBERT
        float c = (0.5 * ndl + 0.5) * (0.5 * ndl + 0.5);
#else
        float c = max(ndl, 0.0);
#endif
#if defined(OBJECT_TOON)
        if (g_bands > 0) c = toon_even(c, g_bands);
#ifdef TOON_BANDS
        else if (g_bands < 0) c = toon(c);
#endif
#elif defined(TOON_BANDS)
        c = toon(c);
#endif
        L += kd * ((a.w / max(rr, u_r2_min)) * c);         // eq. (1); a.w = sqrt(N) I_i
        if (ndl > 0.0) {
            vec3 hv = lh + v;
            float hl = length(hv);
            vec3 H = hl > 1e-4 ? hv / hl : n;   // eq. (3); l + v = 0: a shorter sum is rounding noise
#ifdef ALPHA_VIEW
            L += vec3(Ip * spec_power(v, H));                  // eq. (2)
#else
            L += vec3(Ip * spec_power(n, H));                  // eq. (2)
#endif
        }
    }
#ifdef RIM
    float f = 1.0 - max(dot(n, v), 0.0);                  // (T2); pow(0, y) is undefined (8.2)
    L += u_rim * (f > 0.0 ? exp2(u_rim_power * log2(f)) : 0.0);
#endif
    return L;
}

void main() {
    ivec2 q = frag_pixel();
    vec4 nd = texelFetch(u_normal_depth, q, 0);
    float z = nd.w;
    vec3 C;
    float cover = z > 0.0 ? 1.0 : 0.0;
    vec3 lit = vec3(0.0);
    if (z > 0.0) {
        vec2 pix = vec2(q) * u_grid.x + u_grid.y + u_pixel_offset;
        vec2 ndc = vec2((pix.x + 0.5) / u_full_size.x * 2.0 - 1.0,
                        1.0 - (pix.y + 0.5) / u_full_size.y * 2.0);
        vec3 p = u_ortho ? vec3(ndc * u_half_extent, -z) : vec3(ndc * u_half_extent * z, -z);
#ifdef TEXEL_POSITION
        p = texelFetch(u_texel_position, q, 0).xyz;
#endif
        vec3 v = u_ortho ? vec3(0.0, 0.0, 1.0) : -p / length(p);
        vec3 n = nd.xyz;
#ifdef TEXEL_POSITION
        n = texelFetch(u_texel_normal, q, 0).xyz;
#endif
        float nn = dot(n, n);
        n = nn > 1e-24 ? n * inversesqrt(nn) : v;        // a zero normal faces the eye
        vec3 kd = decode_codes(texelFetch(u_albedo, q, 0).rgb);
#ifdef OBJECT_TOON
        g_bands = int(object_flags(object_at(q)).x);
#endif
        lit = shade(kd, n, p, v);
        C = to_codes(srgb_encode(lit));
    } else {
        C = to_codes(u_background);
    }
    o_color = vec4(C, cover);
    o_gray = vec4(255.0 * (C.r + C.g + C.b) / 3.0, 0.0, 0.0, 0.0);
#ifdef WRITE_LIT
    o_lit = vec4(lit, cover);
#endif
}
