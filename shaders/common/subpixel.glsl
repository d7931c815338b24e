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
