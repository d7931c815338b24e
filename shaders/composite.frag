// Stage 10 on the block grid: outline blocks (dilated by width - 1 blocks) take the outline colour,
// after the dither; alpha = 1, or the block's coverage with a transparent background.
uniform sampler2D u_dithered;
uniform sampler2D u_outline;
uniform bool u_has_outline;
uniform int u_radius;           // outline width - 1
uniform vec3 u_outline_color;
uniform bool u_transparent;
out vec4 o_color;
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    ivec2 nb = textureSize(u_dithered, 0);
    vec4 c = texelFetch(u_dithered, b, 0);
    bool outline = false;
    if (u_has_outline) {
        for (int j = -u_radius; j <= u_radius && !outline; ++j)
            for (int i = -u_radius; i <= u_radius; ++i) {
                ivec2 q = b + ivec2(i, j);
                if (all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, nb))
                    && texelFetch(u_outline, q, 0).r > 0.5) { outline = true; break; }
            }
    }
    vec3 rgb = outline ? u_outline_color : c.rgb;
    float a = u_transparent ? (outline ? 1.0 : c.a) : 1.0;
    o_color = vec4(rgb, a);
}
