// Line stage, step 1 (issue 20; docs/lines.md; reference/lines.py classify / line_state): the
// outline blocks (dilated by OUTLINE_R blocks, as the composite does) classified outer (on the
// background, against it, or against a farther object) or inner, each class kept or not.
// With HUE / INDEX it also writes the fills' preparation of each block (common/fills_prep.glsl:
// the hue-shifted colour, the colour index), so that the fills need no pass of their own for
// them (llvmpipe pays a fixed cost per pass on the small block grid).
#include "common/line_state.glsl"
#if defined(HUE) || defined(INDEX)
#include "common/fills_prep.glsl"
#endif
uniform sampler2D u_block;          // pixelated C, alpha = coverage
#ifdef HAS_OUTLINE
uniform sampler2D u_outline;        // r > 0.5: outline block
#endif
#ifdef HAS_IDS
uniform sampler2D u_ids;            // R32F object ids (full resolution or block)
uniform sampler2D u_normal_depth;   // a = linear depth
uniform int u_ids_P;                // PixelSize for a full-resolution buffer, 1 for a block one
#endif
uniform bool u_outer_on;
uniform bool u_inner_on;
#ifdef OBJECT_LINES
// per-object keys (docs/objects.md): the object table (passes/objects.py), texel (id, 0).y =
// outline, .z = edges, texel (id, 2).y / .z = outer / inner lines (1 = on)
uniform sampler2D u_objects;
#endif
layout(location = 0) out vec4 o_state;
#ifdef HUE
layout(location = 1) out vec4 o_color;
#define INDEX_LOCATION 2
#else
#define INDEX_LOCATION 1
#endif
#ifdef INDEX
layout(location = INDEX_LOCATION) out vec4 o_index;
#endif

ivec2 g_nb;
bool inside(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nb)); }

#ifdef HAS_IDS
ivec2 centre(ivec2 b) {
    ivec2 size = textureSize(u_ids, 0);
    return u_ids_P <= 1 ? min(b, size - 1) : min(b * u_ids_P + u_ids_P / 2, size - 1);
}
float key_of(ivec2 b) {
    float id = floor(texelFetch(u_ids, centre(b), 0).r + 0.5);
    return id > 0.0 ? id : -1.0;
}
float depth_of(ivec2 b) { return texelFetch(u_normal_depth, centre(b), 0).a; }
#else
float key_of(ivec2 b) { return texelFetch(u_block, b, 0).a > 0.5 ? 0.0 : -1.0; }
#endif

void main() {
    ivec2 b = ivec2(gl_FragCoord.xy);
    g_nb = textureSize(u_block, 0);
    float k = key_of(b);
#if defined(HUE) || defined(INDEX)
    vec4 c = hue_shifted(texelFetch(u_block, b, 0));
#ifdef HUE
    o_color = c;
#endif
#ifdef INDEX
    o_index = packed_index(c.rgb);
#endif
#endif
    bool line = false;
#ifdef HAS_OUTLINE
    for (int j = -OUTLINE_R; j <= OUTLINE_R; ++j)
        for (int i = -OUTLINE_R; i <= OUTLINE_R; ++i) {
            ivec2 q = b + ivec2(i, j);
            line = line || (inside(q) && texelFetch(u_outline, q, 0).r > 0.5);
        }
#endif
    bool outer = k < 0.0;
    if (line) {
        for (int s = 0; s < 4; ++s) {
            ivec2 q = b + N4[s];
            if (!inside(q)) continue;
            float n = key_of(q);
            if (n == k) continue;
#ifdef HAS_IDS
            if (n < 0.0 || depth_of(q) > depth_of(b)) outer = true;
#else
            outer = true;
#endif
        }
        line = outer ? u_outer_on : u_inner_on;
#ifdef OBJECT_LINES
        // the object of the line: its own, or on the background the largest id beside it
        float id = k;
        for (int s = 0; s < 4; ++s) {
            ivec2 q = b + N4[s];
            if (k < 0.0 && inside(q)) id = max(id, key_of(q));
        }
        int obj = id > 0.0 && id < float(textureSize(u_objects, 0).x) ? int(id) : 0;
        vec4 f0 = texelFetch(u_objects, ivec2(obj, 0), 0);
        vec4 f2 = texelFetch(u_objects, ivec2(obj, 2), 0);
        bool kept = f0.y > 0.5 && (k < 0.0 || f0.z > 0.5) && (outer ? f2.y : f2.z) > 0.5;
        line = line && kept;
#endif
    }
    o_state = vec4(line ? 1.0 : 0.0, line && outer ? 1.0 : 0.0, -1.0, k);
}
