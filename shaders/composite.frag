// Stage 10 on the block grid: outline blocks (dilated by width - 1 blocks) take the outline colour,
// after the dither; alpha = 1, or the block's coverage with a transparent background.
// OUTLINE_R = outline width - 1, compile-time (llvmpipe unrolls the dilation window).
uniform sampler2D u_dithered;
#ifdef HAS_OUTLINE
uniform sampler2D u_outline;
#endif
uniform vec3 u_outline_color;
uniform bool u_transparent;
out vec4 o_color;
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    vec4 c = texelFetch(u_dithered, b, 0);
    bool outline = false;
#ifdef HAS_OUTLINE
    ivec2 nb = textureSize(u_dithered, 0);
    for (int j = -OUTLINE_R; j <= OUTLINE_R; ++j)
        for (int i = -OUTLINE_R; i <= OUTLINE_R; ++i) {
            ivec2 q = b + ivec2(i, j);
            bool inside = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, nb));
            outline = outline || (inside && texelFetch(u_outline, clamp(q, ivec2(0), nb - 1), 0).r > 0.5);
        }
#endif
    vec3 rgb = outline ? u_outline_color : c.rgb;
    float a = u_transparent ? (outline ? 1.0 : c.a) : 1.0;
    o_color = vec4(rgb, a);
}
