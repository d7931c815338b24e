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
#ifdef LINE_STATE
// the line stage (issue 20; docs/lines.md; reference/fills.py composite_blocks): line blocks
// in their class colour or sel-out (the fill a line borders, darkened in OKLab, then snapped to
// the palette or the levels); a block the thinning removed into another region shows the block
// of that side
#include "common/line_state.glsl"
uniform sampler2D u_state;
uniform vec3 u_outer_color;
uniform vec3 u_inner_color;
#ifdef OBJECT_LINE_COLOR
// an object's own outline_color (docs/objects.md) colours its line blocks, both classes, over
// the class colour and sel-out: the object table's texel (id, 1) = (colour, has colour)
uniform sampler2D u_objects;
#endif
#ifdef SELOUT
#include "common/srgb.glsl"
#include "common/oklab.glsl"
uniform float u_darken;
#ifdef SELOUT_PALETTE
uniform sampler2D u_palette;    // n x 3: row 0 = sRGB, row 2 = OKLab
uniform int u_palette_size;
vec3 snap(vec3 c) {
    vec3 lab = oklab(srgb_decode(c));
    int best = 0;
    float bd = 1e30;
    for (int i = 0; i < u_palette_size; ++i) {
        vec3 d = lab - texelFetch(u_palette, ivec2(i, 2), 0).rgb;
        float dd = dot(d, d);
        if (dd < bd) { bd = dd; best = i; }
    }
    return texelFetch(u_palette, ivec2(best, 0), 0).rgb;
}
#else
uniform int u_levels;
float snap1(float v) {
    float best = 0.0, bd = 1e30;
    for (int k = 0; k < u_levels; ++k) {
        float code = floor(float(k) * 255.0 / float(u_levels - 1) + 0.5);
        float d = abs(v * 255.0 - code);
        if (d < bd) { bd = d; best = code; }
    }
    return best / 255.0;
}
vec3 snap(vec3 c) { c = clamp(c, 0.0, 1.0); return vec3(snap1(c.r), snap1(c.g), snap1(c.b)); }
#endif
vec3 selout(vec3 fill) {
    vec3 lab = oklab(srgb_decode(fill));
    lab.x *= 1.0 - u_darken;
    vec3 c = snap(srgb_encode(clamp(oklab_linear(lab), 0.0, 1.0)));
    return floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5) / 255.0;
}
#endif
ivec2 g_nbl;
bool in_grid(ivec2 q) { return all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nbl)); }
bool line_block(ivec2 q) { return in_grid(q) && texelFetch(u_state, q, 0).r > 0.5; }
// the colour of line block q: its class colour, or sel-out: the fill it borders (its first
// non-line covered 4-neighbour of its own region, else of any), darkened and snapped
vec3 line_color(ivec2 q) {
    vec4 st = texelFetch(u_state, q, 0);
    vec3 oc = st.g > 0.5 ? u_outer_color : u_inner_color;
#ifdef SELOUT
    int own = -1, other = -1;
    for (int s = 0; s < 4; ++s) {
        ivec2 r = q + N4[s];
        if (!in_grid(r)) continue;
        vec4 sr = texelFetch(u_state, r, 0);
        if (sr.r > 0.5 || sr.a < 0.0) continue;
        if (sr.a == st.a) { if (own < 0) own = s; }
        else if (other < 0) other = s;
    }
    int f = own >= 0 ? own : other;
    if (f >= 0) oc = selout(texelFetch(u_dithered, q + N4[f], 0).rgb);
#endif
    return oc;
}
#ifdef SELOUT
ivec3 code(vec3 c) { return ivec3(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5)); }
// darker first: integer Rec. 709 luma, then the codes (reference/fills.py _darkness)
bool darker(ivec3 a, ivec3 b) {
    int la = 2126 * a.r + 7152 * a.g + 722 * a.b, lb = 2126 * b.r + 7152 * b.g + 722 * b.b;
    if (la != lb) return la < lb;
    if (a.r != b.r) return a.r < b.r;
    if (a.g != b.g) return a.g < b.g;
    return a.b < b.b;
}
// sel-out along a line (reference/fills.py uniform_runs): a line block none of whose line
// 4-neighbours shares its colour takes the first line 4-neighbour's that keeps its own
// (another of its line 4-neighbours shares it), else the darkest of it and them
vec3 run_color(ivec2 b) {
    vec3 c = line_color(b);
    ivec3 k = code(c);
    vec3 nc[4];
    bool nl[4];
    bool any_line = false;
    for (int s = 0; s < 4; ++s) {
        nl[s] = line_block(b + N4[s]);
        if (!nl[s]) continue;
        any_line = true;
        nc[s] = line_color(b + N4[s]);
        if (code(nc[s]) == k) return c;
    }
    if (!any_line) return c;
    for (int s = 0; s < 4; ++s) {
        if (!nl[s]) continue;
        ivec2 q = b + N4[s];
        ivec3 kq = code(nc[s]);
        for (int t = 0; t < 4; ++t) {
            ivec2 r = q + N4[t];
            if (r != b && line_block(r) && code(line_color(r)) == kq) return nc[s];
        }
    }
    vec3 best = c;
    ivec3 kb = k;
    for (int s = 0; s < 4; ++s) {
        if (nl[s] && darker(code(nc[s]), kb)) { best = nc[s]; kb = code(nc[s]); }
    }
    return best;
}
#endif
#endif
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
#ifdef LINE_STATE
    g_nbl = textureSize(u_dithered, 0);
    vec4 st = texelFetch(u_state, b, 0);
    int take = int(floor(st.b + 0.5));
    if (take >= 0) c = texelFetch(u_dithered, b + N4[take], 0);
    if (st.r > 0.5) {
        outline = true;
#ifdef SELOUT
        oc = run_color(b);
#else
        oc = line_color(b);
#endif
#ifdef OBJECT_LINE_COLOR
        // the line's object, as the line stage keeps it: its own, or on the background the
        // largest id among its 4 neighbours
        float id = st.a;
        for (int s = 0; s < 4; ++s) {
            ivec2 q = b + N4[s];
            if (st.a < 0.0 && all(greaterThanEqual(q, ivec2(0))) && all(lessThan(q, g_nbl)))
                id = max(id, texelFetch(u_state, q, 0).a);
        }
        int obj = id > 0.0 && id < float(textureSize(u_objects, 0).x) ? int(id) : 0;
        vec4 own_color = texelFetch(u_objects, ivec2(obj, 1), 0);
        if (own_color.a > 0.5) oc = own_color.rgb;
#endif
    }
#endif
    vec3 rgb = outline ? oc : c.rgb;
    float a = u_transparent ? (outline ? 1.0 : c.a) : 1.0;
    o_color = vec4(rgb, a);
}
