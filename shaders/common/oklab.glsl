// OKLab (Ottosson 2020) of a linear sRGB colour, float32. Cube roots as exp2(log2(x) / 3) for
// x > 0 (the LMS responses of colours in 0..1 are >= 0). docs/algorithm.md, stage 9, rule 'pair'.
const mat3 OKLAB_M1 = mat3(0.4122214708, 0.2119034982, 0.0883024619,     // columns
                           0.5363325363, 0.6806995451, 0.2817188376,
                           0.0514459929, 0.1073969566, 0.6299787005);
const mat3 OKLAB_M2 = mat3(0.2104542553, 1.9779984951, 0.0259040371,
                           0.7936177850, -2.4285922050, 0.7827717662,
                           -0.0040720468, 0.4505937099, -0.8086757660);
float cbrt_pos(float x) { return x > 0.0 ? exp2(log2(x) * (1.0 / 3.0)) : 0.0; }
vec3 oklab(vec3 lin) {
    vec3 lms = OKLAB_M1 * lin;
    return OKLAB_M2 * vec3(cbrt_pos(lms.x), cbrt_pos(lms.y), cbrt_pos(lms.z));
}
// the inverse: linear sRGB of an OKLab colour (not clamped; issue 20's ramps and sel-out)
const mat3 OKLAB_M2_INV = mat3(1.0, 1.0, 1.0,
                               0.3963377774, -0.1055613458, -0.0894841775,
                               0.2158037573, -0.0638541728, -1.2914855480);
const mat3 OKLAB_M1_INV = mat3(4.0767416621, -1.2684380046, -0.0041960863,
                               -3.3077115913, 2.6097574011, -0.7034186147,
                               0.2309699292, -0.3413193965, 1.7076147010);
vec3 oklab_linear(vec3 lab) {
    vec3 l = OKLAB_M2_INV * lab;
    return OKLAB_M1_INV * (l * l * l);
}
