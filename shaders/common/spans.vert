// One span of tiles per tile row instead of the full-screen triangle (passes/coverage.py): vertex
// k is corner k % 6 of the rectangle of row k / 6 (two triangles) from tile x0 to tile x1 of
// u_spans; a row with no span collapses to a point, so the pixels outside the spans are never
// rasterised and cost nothing. Corners are clamped to the target (partial tiles at the right and
// top). DEPTH_FAR as in fullscreen.vert.
uniform sampler2D u_spans;      // RG32F, one texel a row of TILE x TILE tiles: (x0, x1) in tiles
uniform vec2 u_target;          // the target's W, H in pixels
void main() {
    int row = gl_VertexID / 6, k = gl_VertexID - 6 * (gl_VertexID / 6);
    vec2 span = texelFetch(u_spans, ivec2(0, row), 0).rg;
    float x = (k == 1 || k == 2 || k == 4) ? span.y : span.x;
    float y = float(row + ((k == 2 || k == 4 || k == 5) ? 1 : 0));
    vec2 px = min(vec2(x, y) * float(TILE), u_target);
#ifdef DEPTH_FAR
    float z = 1.0;
#else
    float z = 0.0;
#endif
    gl_Position = span.y > span.x ? vec4(px / u_target * 2.0 - 1.0, z, 1.0)
                                  : vec4(-2.0, -2.0, z, 1.0);
}
