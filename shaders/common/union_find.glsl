// Union-find with atomics over the candidate list (Playne & Hawick 2018 style): labels point to
// a smaller slot, roots to themselves. Needs common/candidates.glsl.
uint uf_find(uint x) {
    uint p = L[x];
    while (p != x) { x = p; p = L[x]; }
    return x;
}

void uf_union(uint a, uint b) {
    for (int guard = 0; guard < 1048576; ++guard) {
        a = uf_find(a);
        b = uf_find(b);
        if (a == b) return;
        if (a < b) {
            uint old = atomicMin(L[b], a);
            if (old == b) return;
            b = old;
        } else {
            uint old = atomicMin(L[a], b);
            if (old == a) return;
            a = old;
        }
    }
}
