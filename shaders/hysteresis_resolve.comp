// Stage 6 (exact, compute): point every candidate at its root; strong pixels mark their root.
layout(local_size_x = 64) in;
#include "common/candidates.glsl"
#include "common/union_find.glsl"
void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= counts[0]) return;
    uint r = uf_find(k);
    L[k] = r;
    if ((cand[k] & STRONG_BIT) != 0u) S[r] = 1u;
}
