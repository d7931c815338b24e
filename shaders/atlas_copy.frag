// Sprite atlas (pixelview/atlas.py, docs/sprites.md "Atlas batching"): one frame's stage-1
// textures copied texel for texel into its tile of an atlas page. Drawn with the tile as the
// viewport; q = the frame's own pixel (gl_FragCoord - the tile's origin). texelFetch and the
// same target formats: every value arrives unchanged (RGBA8 codes, float32 values, the depth).
uniform sampler2D u_color;          // the lighting's display colour C (RGBA8, alpha = coverage)
uniform sampler2D u_gray;           // its greyscale
uniform sampler2D u_depth;          // the G-buffer's depth attachment (compare mode off)
uniform ivec2 u_origin;             // the tile's first pixel in the atlas
#ifdef GBUFFER
uniform sampler2D u_normal_depth;
uniform sampler2D u_ids;
#endif
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_gray;
#ifdef GBUFFER
layout(location = 2) out vec4 o_normal_depth;
layout(location = 3) out vec4 o_ids;
#endif

void main() {
    ivec2 q = ivec2(gl_FragCoord.xy) - u_origin;
    o_color = texelFetch(u_color, q, 0);
    o_gray = texelFetch(u_gray, q, 0);
#ifdef GBUFFER
    o_normal_depth = texelFetch(u_normal_depth, q, 0);
    o_ids = texelFetch(u_ids, q, 0);
#endif
    gl_FragDepth = texelFetch(u_depth, q, 0).r;
}
