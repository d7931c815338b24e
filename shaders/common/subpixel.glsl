// Stage 7, eq. (8) with n = 2, centred on the peak (docs/algorithm.md): the Lagrange parabola
// through three magnitudes along the dominant gradient axis, around m(0) or around the larger
// neighbour; returns the vertex offset t in [-1.5, 1.5] from the pixel.
float parabola_vertex(float a, float b, float c) {
    float den = a - 2.0 * b + c;
    // no peak / zero denominator -> 0; the division is evaluated in every lane, then selected
    float t = 0.5 * (a - c) / (den < 0.0 ? den : -1.0);
    return den < -1e-6 * max(b, 1.0) ? clamp(t, -0.5, 0.5) : 0.0;
}

float subpixel_offset(float m2, float m1, float m0, float p1, float p2) {
    float t = parabola_vertex(m1, m0, p1);
    if (m1 > m0 && m1 >= p1) t = parabola_vertex(m2, m1, m0) - 1.0;
    if (p1 > m0 && p1 > m1) t = parabola_vertex(m0, p1, p2) + 1.0;
    return t;
}

// Stage 8's outline rule: the block holding the refined point p + d, floor((p + d + 0.5) / P).
// tile > 0 (a sprite atlas page of tiles of tile pixels, a multiple of P: pixelview/atlas.py): the
// rounding is done on p's place inside its tile, so every tile rounds as a frame at the origin does
// (p + d in float32 rounds differently at x = 1400 than at x = 100); tile = 0: the frame itself.
ivec2 refined_block(ivec2 p, vec2 d, int P, ivec2 tile) {
    ivec2 local = tile.x > 0 ? p - (p / max(tile, ivec2(1))) * tile : p;
    return (p - local) / P + ivec2(floor((vec2(local) + d + 0.5) / float(P)));
}
