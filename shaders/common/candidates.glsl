// The candidate list of the compute path (stage 6): the NMS pass appends every candidate pixel;
// union-find then runs over the list only (llvmpipe charges every invocation, busy or not).
// counts[0] = candidates, counts[1] = edges, counts[2..4] = indirect dispatch arguments.
#define STRONG_BIT 0x80000000u
layout(std430, binding = 0) coherent buffer Counts { uint counts[8]; };
layout(std430, binding = 1) coherent buffer Cand { uint cand[]; };    // pixel | STRONG_BIT
layout(std430, binding = 2) coherent buffer Slot { uint slot[]; };    // pixel -> list slot + 1 (0: none)
layout(std430, binding = 3) coherent buffer Labels { uint L[]; };     // union-find parents
layout(std430, binding = 4) coherent buffer Strong { uint S[]; };     // root holds a strong pixel
