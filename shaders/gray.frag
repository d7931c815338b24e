// Stage 2 for a colour image that did not come from the lighting pass (stylize, block-resolution
// edges): gray = 255 * mean(R, G, B) of the display colour (the paper's greyscale, 3.2.1).
#include "common/pixel.glsl"
uniform sampler2D u_color;
out vec4 o_gray;
void main() {
    vec3 c = texelFetch(u_color, frag_pixel(), 0).rgb;
    o_gray = vec4(255.0 * (c.r + c.g + c.b) / 3.0, 0.0, 0.0, 0.0);
}
