// Stage 6 (growth variant): the strong pixels seed the edge set (target cleared to 0 first).
#include "common/pixel.glsl"
uniform sampler2D u_class;
out vec4 o_edge;
void main() {
    if (texelFetch(u_class, frag_pixel(), 0).r < 0.75) discard;
    o_edge = vec4(1.0);
}
