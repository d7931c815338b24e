// Stage 6 (compute path): indirect dispatch arguments for the list passes (64 per group).
layout(local_size_x = 1) in;
#include "common/candidates.glsl"
uniform int u_which;   // 0: over the candidates, 1: over the edges
void main() {
    uint n = counts[u_which];
    counts[2] = (n + 63u) / 64u;
    counts[3] = 1u;
    counts[4] = 1u;
}
