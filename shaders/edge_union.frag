// Stage 7b, edge.source = both: the union of the Canny and the geometry edge maps.
#include "common/pixel.glsl"
uniform sampler2D u_a;
uniform sampler2D u_b;
out vec4 o_edge;
void main() {
    ivec2 p = frag_pixel();
    o_edge = vec4(max(texelFetch(u_a, p, 0).r, texelFetch(u_b, p, 0).r));
}
