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
#ifdef OBJECT_OUTLINE
// per-object outlines (docs/objects.md). The object of an outline block: its centre sample's;
// for a background block, the largest id among its 8 neighbours' (the object it outlines).
// Kept when that object's outline is on and, for a block of the object itself, its edges are.
#include "common/objects.glsl"
bool outline_kept(ivec2 q, ivec2 nb, out int id) {
    id = block_object(q);
    bool own = id > 0;
    if (!own) {
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                ivec2 r = q + ivec2(i, j);
                if (all(greaterThanEqual(r, ivec2(0))) && all(lessThan(r, nb)))
                    id = max(id, block_object(r));
            }
    }
    vec4 f = object_flags(id);
    return f.y > 0.5 && (!own || f.z > 0.5);
}
#endif
void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    vec4 c = texelFetch(u_dithered, b, 0);
    bool outline = false;
    vec3 oc = u_outline_color;
#ifdef HAS_OUTLINE
    ivec2 nb = textureSize(u_dithered, 0);
#ifdef OBJECT_OUTLINE
    int best = 0;        // the largest object id among the kept outline blocks: its colour
#endif
    for (int j = -OUTLINE_R; j <= OUTLINE_R; ++j)
        for (int i = -OUTLINE_R; i <= OUTLINE_R; ++i) {
            ivec2 q = b + ivec2(i, j);
            bool inside = all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, nb));
            bool hit = inside && texelFetch(u_outline, clamp(q, ivec2(0), nb - 1), 0).r > 0.5;
#ifdef OBJECT_OUTLINE
            int id;
            if (hit && outline_kept(q, nb, id)) {
                outline = true;
                best = max(best, id);
            }
#else
            outline = outline || hit;
#endif
        }
#ifdef OBJECT_OUTLINE
    vec4 own = object_color(best);
    if (own.a > 0.5) oc = own.rgb;
#endif
#endif
    vec3 rgb = outline ? oc : c.rgb;
    float a = u_transparent ? (outline ? 1.0 : c.a) : 1.0;
    o_color = vec4(rgb, a);
}
