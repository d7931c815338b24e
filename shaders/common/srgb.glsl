// IEC 61966-2-1 sRGB transfer functions (docs/algorithm.md, conventions).
vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    vec3 lo = c * 12.92;
    vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.0031308))));
}
vec3 srgb_decode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    vec3 lo = c / 12.92;
    vec3 hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return mix(hi, lo, vec3(lessThanEqual(c, vec3(0.04045))));
}

// Exact decoding of 8-bit codes (c = code / 255) through the float64-built table of
// GPU.srgb_decode_lut(); hardware sRGB decoding is only approximate.
uniform sampler2D u_srgb_lut;
float decode_code(float c) { return texelFetch(u_srgb_lut, ivec2(int(c * 255.0 + 0.5), 0), 0).r; }
vec3 decode_codes(vec3 c) { return vec3(decode_code(c.r), decode_code(c.g), decode_code(c.b)); }
// The 8-bit code of a value in 0..1 (round half up), as a value in 0..1.
vec3 to_codes(vec3 c) { return floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5) / 255.0; }
