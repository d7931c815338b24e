// Only used work (issue 13): per row of tiles, the span of tiles to shade (x0, x1: first and one
// past the last, in tiles; x1 <= x0 = none): from the first to the last tile that has a covered
// tile (coverage_tiles.frag) within DILATE tiles in the Chebyshev distance. One fragment per row
// of a 1-texel-wide target.
uniform sampler2D u_tiles;
out vec4 o_span;
void main() {
    int y = int(gl_FragCoord.y);
    ivec2 n = textureSize(u_tiles, 0);
    int x0 = n.x, x1 = -1;
    for (int j = max(y - DILATE, 0); j <= min(y + DILATE, n.y - 1); ++j)
        for (int i = 0; i < n.x; ++i)
            if (texelFetch(u_tiles, ivec2(i, j), 0).r > 0.5) {
                x0 = min(x0, i);
                x1 = max(x1, i);
            }
    o_span = vec4(float(max(x0 - DILATE, 0)), float(min(x1 + DILATE + 1, n.x)), 0.0, 0.0);
}
