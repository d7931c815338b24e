// Only used work (issue 13, docs/performance.md): 1 where the TILE x TILE tile of the G-buffer
// holds a covered pixel (depth < 1: the pixels the lighting shades, everything else keeps the
// background's clear values), else 0. One fragment per tile; texels past the last row or column
// are clamped to it (they repeat a texel of the tile). With GLSL >= 400 one textureGather reads
// four texels (llvmpipe charges per fetch call).
uniform sampler2D u_depth;      // the G-buffer's depth (compare mode off)
out vec4 o_cover;
void main() {
    ivec2 t = ivec2(gl_FragCoord.xy) * TILE;
    float m = 1.0;
#if GLSL_VERSION >= 400
    vec2 inv = 1.0 / vec2(textureSize(u_depth, 0));
    for (int j = 0; j < TILE; j += 2)
        for (int i = 0; i < TILE; i += 2) {
            vec4 g = textureGather(u_depth, (vec2(t + ivec2(i, j)) + 1.0) * inv);
            m = min(m, min(min(g.x, g.y), min(g.z, g.w)));
        }
#else
    ivec2 last = textureSize(u_depth, 0) - 1;
    for (int j = 0; j < TILE; ++j)
        for (int i = 0; i < TILE; ++i)
            m = min(m, texelFetch(u_depth, min(t + ivec2(i, j), last), 0).r);
#endif
    o_cover = vec4(m < 1.0 ? 1.0 : 0.0, 0.0, 0.0, 0.0);
}
