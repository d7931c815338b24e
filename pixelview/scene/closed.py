"""Is a mesh a closed, consistently wound, outward-facing surface? (Then back faces can be
culled: none can ever be seen.) In bounded memory (issue 14): the directed edges are checked
one range of vertices at a time instead of sorting all 3 x triangles of them at once."""

from __future__ import annotations

import numpy as np

from . import normals
from .normals import blocks, cross, gather, group_by_vertex, index_dtype, vertex_ranges

#: Faces below which the volume is summed as one array (bit-identical to the code this
#: replaced); above, block sums are added (the sign can differ only for a shell of zero volume)
_WHOLE_VOLUME = 1 << 21


def bounds(pos) -> tuple[np.ndarray, np.ndarray]:
    """float64 (min, max) per axis of ``pos``, reduced row by row as one array would be."""
    lo = hi = None
    for s, e in blocks(pos.shape[0]):
        p = np.asarray(pos[s:e], dtype=np.float64)
        if lo is None:
            lo, hi = p.min(axis=0), p.max(axis=0)
        else:
            lo = np.concatenate([lo[None], p]).min(axis=0)
            hi = np.concatenate([hi[None], p]).max(axis=0)
    return lo, hi


def closed_outward(pos, faces, lohi=None) -> bool:
    """True when the triangles (welded within 1e-6 of their extent) form closed surfaces
    with consistent winding (every directed edge once, its reverse once) enclosing a positive
    volume: then culling back faces hides nothing, and the rasteriser does half the work."""
    m = faces.shape[0]
    if m < 4:
        return False
    # readers' copies of one corner can differ in the last bits (2.7e-16 in an STL): weld on a
    # grid of 1e-6 of the extent (a crack that narrow is invisible, so culling it hides nothing)
    lo, hi = lohi if lohi is not None else bounds(pos)
    cell = max(float(np.max(hi - lo)), 1e-30) * 1e-6
    n = pos.shape[0]
    key = _grid_keys(pos, lo, cell)
    # (no np.unique: for a large int64 array it takes 7x the array's memory)
    key.sort()
    nid = 1 + int(np.count_nonzero(key[1:] != key[:-1])) if n else 0
    del key
    if nid == n:                              # nothing welded: the vertex ids will do
        w = faces.reshape(-1) if faces.flags.c_contiguous and faces.dtype.kind in "iu" \
            else np.ascontiguousarray(faces, dtype=index_dtype(n)).reshape(-1)
    else:
        key = _grid_keys(pos, lo, cell)
        order = np.argsort(key, kind="stable")
        new = np.ones(n, dtype=bool)
        sk = key[order]
        del key
        new[1:] = sk[1:] != sk[:-1]
        del sk
        ids = np.empty(n, dtype=index_dtype(nid))
        ids[order] = np.cumsum(new, dtype=ids.dtype) - 1
        del order, new
        w = np.empty(3 * m, dtype=index_dtype(nid))
        for s, e in blocks(m):
            w[3 * s:3 * e] = ids[np.asarray(faces[s:e], dtype=np.int64)].ravel()
        del ids
    if not _edge_sums_match(w) or not _edges_paired(w, nid):
        return False
    del w
    return _volume(pos, faces) > 0.0


def _grid_keys(pos, lo, cell) -> np.ndarray:
    """One int64 per vertex: its cell on the weld grid (three 21-bit coordinates; the grid
    spans 1e6 cells per axis at most)."""
    key = np.empty(pos.shape[0], dtype=np.int64)
    for s, e in blocks(pos.shape[0]):
        q = np.rint((gather(pos, slice(s, e)) - lo) / cell).astype(np.int64)
        key[s:e] = (q[:, 0] << 42) | (q[:, 1] << 21) | q[:, 2]
    return key


def _mix(x):
    """splitmix64's finaliser: a well-spread 64-bit hash of each uint64."""
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


def _edge_sums_match(w) -> bool:
    """A streaming test that never says False wrongly: when the directed edges (a, b) and
    their reverses are the same multiset, the sums (mod 2^64) of a hash of each are equal. An
    open mesh (one border edge is enough) almost surely fails it, without grouping corners."""
    fwd = rev = np.uint64(0)
    with np.errstate(over="ignore"):
        for s, e in blocks(w.size // 3, 4):
            f = np.asarray(w[3 * s:3 * e], dtype=np.uint64).reshape(-1, 3)
            for i, j in ((0, 1), (1, 2), (2, 0)):
                a, b = f[:, i], f[:, j]
                fwd += np.sum(_mix((a << np.uint64(32)) | b), dtype=np.uint64)
                rev += np.sum(_mix((b << np.uint64(32)) | a), dtype=np.uint64)
    return bool(fwd == rev)


def _edges_paired(w, nid: int) -> bool:
    """Every directed edge (a -> b) appears once and so does (b -> a). Checked per range of
    vertices a: the edges leaving a are (a, next corner's vertex), the edges arriving at a
    are (previous corner's vertex, a); they must pair up one to one."""
    order, starts = group_by_vertex(w, nid)
    for v0, v1 in vertex_ranges(starts, 4 * normals.CHUNK):
        c = order[starts[v0]:starts[v1]].astype(np.int64)
        f3 = c - c % 3
        a = w[c].astype(np.int64) * nid
        out = np.sort(a + w[f3 + (c + 1) % 3])
        if np.any(out[1:] == out[:-1]):       # a directed edge twice: inconsistent winding
            return False
        if not np.array_equal(out, np.sort(a + w[f3 + (c + 2) % 3])):   # open
            return False
    return True


def _volume(pos, faces) -> float:
    m = faces.shape[0]
    c = _mean(pos)

    def terms(fc):
        p0, p1, p2 = (gather(pos, fc[:, k]) for k in range(3))
        return (p0 - c) * cross(p1 - c, p2 - c)

    if m <= _WHOLE_VOLUME:
        return float(np.sum(terms(np.asarray(faces, dtype=np.int64))))
    return float(sum(float(np.sum(terms(np.asarray(faces[s:e], dtype=np.int64))))
                     for s, e in blocks(m)))


def _mean(pos) -> np.ndarray:
    """``pos.mean(axis=0)`` in float64 as one array would give it for small meshes."""
    if pos.shape[0] <= _WHOLE_VOLUME:
        return np.asarray(pos, dtype=np.float64).mean(axis=0)
    total = np.zeros(3)
    for s, e in blocks(pos.shape[0]):
        total += gather(pos, slice(s, e)).sum(axis=0)
    return total / pos.shape[0]
