// Loads the texels [p - WIN_R, p + WIN_R + 1]^2 of a one-channel texture into WIN[] (replicate
// border: the textures clamp to edge). WIN(i, j) is the texel at offset (i, j), i, j in
// -WIN_R .. WIN_R + 1. With GLSL >= 400 one textureGather brings four texels (llvmpipe charges
// per fetch call, not per texel); on GLSL 330 the same window comes from texelFetch.
// Needs WIN_R defined before the include.
#define WIN_N (2 * WIN_R + 2)
#define WIN(i, j) WIN_DATA[((j) + WIN_R) * WIN_N + ((i) + WIN_R)]
float WIN_DATA[WIN_N * WIN_N];

void load_window(sampler2D t, ivec2 p) {
#if GLSL_VERSION >= 400
    vec2 inv = 1.0 / vec2(textureSize(t, 0));
    for (int by = 0; by < WIN_N; by += 2)
        for (int bx = 0; bx < WIN_N; bx += 2) {
            // the 2x2 footprint whose top-left texel is p - WIN_R + (bx, by)
            vec4 g = textureGather(t, (vec2(p - WIN_R + ivec2(bx, by)) + 1.0) * inv);
            WIN_DATA[by * WIN_N + bx] = g.w;
            WIN_DATA[by * WIN_N + bx + 1] = g.z;
            WIN_DATA[(by + 1) * WIN_N + bx] = g.x;
            WIN_DATA[(by + 1) * WIN_N + bx + 1] = g.y;
        }
#else
    ivec2 size = textureSize(t, 0);
    for (int j = 0; j < WIN_N; ++j)
        for (int i = 0; i < WIN_N; ++i)
            WIN_DATA[j * WIN_N + i] = texelFetch(t, clamp(p - WIN_R + ivec2(i, j), ivec2(0), size - 1), 0).r;
#endif
}
