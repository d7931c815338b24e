// Stage 6 (growth variant): one 3x3 growth step of the edge set through candidate pixels.
// Edges only grow, so the ping-pong target may keep stale zeros: every pixel of the new set is
// written and every other pixel is discarded, and an occlusion query then counts the new set.
#include "common/pixel.glsl"
uniform sampler2D u_class;
uniform sampler2D u_prev;
out vec4 o_edge;
void main() {
    ivec2 p = frag_pixel();
    ivec2 size = textureSize(u_prev, 0);
    bool on = texelFetch(u_prev, p, 0).r > 0.5;
    if (!on && texelFetch(u_class, p, 0).r > 0.25) {
        for (int j = -1; j <= 1 && !on; ++j)
            for (int i = -1; i <= 1; ++i)
                if (texelFetch(u_prev, clamp_pixel(p + ivec2(i, j), size), 0).r > 0.5) { on = true; break; }
    }
    if (!on) discard;
    o_edge = vec4(1.0);
}
