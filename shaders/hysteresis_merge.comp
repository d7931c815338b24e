// Stage 6 (exact, compute): unite each candidate with its candidate 8-neighbours (the four before
// it in scan order suffice: the other four unite with it from their side).
layout(local_size_x = 64) in;
#include "common/candidates.glsl"
#include "common/union_find.glsl"
uniform ivec2 u_size;
void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= counts[0]) return;
    uint pix = cand[k] & ~STRONG_BIT;
    int x = int(pix) % u_size.x, y = int(pix) / u_size.x;
    uint w = uint(u_size.x);
    // slot[] holds list index + 1 (0 = not a candidate: the buffer is cleared to zero)
    if (x > 0 && slot[pix - 1u] != 0u) uf_union(k, slot[pix - 1u] - 1u);
    if (y > 0) {
        uint up = pix - w;
        if (slot[up] != 0u) uf_union(k, slot[up] - 1u);
        if (x > 0 && slot[up - 1u] != 0u) uf_union(k, slot[up - 1u] - 1u);
        if (x + 1 < u_size.x && slot[up + 1u] != 0u) uf_union(k, slot[up + 1u] - 1u);
    }
}
