// Ramps (issue 20; docs/lines.md; reference/fills.py hue_shift): block colours darker than
// u_pivot (OKLab L) move toward the shadow hue, lighter ones toward the highlight hue:
// (a, b) += strength * HUE_CHROMA * w * (cos h, sin h), w = (pivot - L) / pivot or
// (L - pivot) / (1 - pivot) in 0..1; L kept; back to sRGB clipped into the gamut. Background
// blocks (coverage 0) are left as they are.
#include "common/srgb.glsl"
#include "common/oklab.glsl"
uniform sampler2D u_block;
uniform float u_strength;       // art.hue_shift * HUE_CHROMA
uniform float u_pivot;
uniform vec2 u_shadow_dir;      // (cos, sin) of the shadow hue
uniform vec2 u_highlight_dir;
out vec4 o_color;
void main() {
    vec4 c = texelFetch(u_block, ivec2(gl_FragCoord.xy), 0);
    o_color = c;
    if (c.a <= 0.0) return;         // background blocks keep their colour
    vec3 lab = oklab(srgb_decode(c.rgb));
    float ws = clamp((u_pivot - lab.x) / u_pivot, 0.0, 1.0);
    float wh = clamp((lab.x - u_pivot) / (1.0 - u_pivot), 0.0, 1.0);
    lab.yz += u_strength * (ws * u_shadow_dir + wh * u_highlight_dir);
    o_color = vec4(srgb_encode(clamp(oklab_linear(lab), 0.0, 1.0)), c.a);
}
