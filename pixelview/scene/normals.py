"""Vertex normals of a cleaned mesh, in bounded memory (issue 14).

Everything here works on blocks of :data:`CHUNK` faces (or of vertices holding about that many
corners), so besides a few arrays of 4 bytes per corner (the corner labels that become the
output indices, the corners grouped by vertex) the temporaries stay a few MB whatever the mesh:
a 5M-triangle scan has 15M corners, and one float64 array per corner would be 120 MB. The results are bit-identical to the
whole-array formulation they replaced (``tests/legacy_mesh.py``; ``tests/test_loader_memory.py``
compares them): every value is computed by the same float64 operations on the same operands,
and the sums over a vertex's corners are accumulated in corner order (``np.add.at`` continues
the running sum exactly as one ``np.bincount`` over all corners does).

Positions may be float32 or float64 (``pos`` is never copied to float64 as a whole: each block
is converted, which is exact); faces are any integer array (a strided view of a file's records
included).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

#: Faces per block (a float64 temporary of a block, 3 values per face: 0.8 MB)
CHUNK = 1 << 15
#: Dihedral angle above which an edge is sharp: the normals split there (flat shading on each
#: side). 40 degrees keeps a decimated bunny smooth and a CAD part's 45/90 degree edges crisp.
CREASE_ANGLE_DEG = 40.0


def index_dtype(n: int):
    return np.int32 if n < 2**31 else np.int64


def blocks(m: int, scale: int = 1):
    """[s, e) row blocks of ``scale`` x :data:`CHUNK` rows (read at each call)."""
    size = CHUNK * scale
    for s in range(0, m, size):
        yield s, min(m, s + size)


def gather(pos, idx) -> np.ndarray:
    """``pos[idx]`` in float64 (exact for float32 sources)."""
    return np.asarray(pos[idx], dtype=np.float64)


def cross(a, b):
    """Row-wise cross product of two n x 3 arrays (faster than np.cross for this shape)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def norm(a):
    return np.sqrt(np.einsum("ij,ij->i", a, a))


def normalize_rows(v):
    ln = np.linalg.norm(v, axis=1)
    return v / np.where(ln > 0, ln, 1.0)[:, None]


def zero_area(pos, faces):
    """Mask of triangles (a block: m x 3 int) with a repeated index or (numerically)
    collinear corners: ``|e1 x e2| <= 1e-10 |e1| |e2|``."""
    rep = ((faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2])
           | (faces[:, 0] == faces[:, 2]))
    p0 = gather(pos, faces[:, 0])
    e1 = gather(pos, faces[:, 1]) - p0
    e2 = gather(pos, faces[:, 2]) - p0
    c = norm(cross(e1, e2))
    scale = norm(e1) * norm(e2)
    return rep | ~(c > 1e-10 * scale) | ~np.isfinite(c)


def face_geometry(pos, faces, angles: bool = True):
    """Unit face normals (m x 3) and corner angles (m x 3, radians) of a block of faces."""
    p0, p1, p2 = gather(pos, faces[:, 0]), gather(pos, faces[:, 1]), gather(pos, faces[:, 2])
    e01, e12, e20 = p1 - p0, p2 - p1, p0 - p2
    fn = cross(e01, -e20)
    ln = norm(fn)
    fu = fn / np.where(ln > 0, ln, 1.0)[:, None]
    if not angles:
        return fu, None
    # |a x b| is twice the triangle's area at every corner: atan2(2A, a.b) is accurate for
    # tiny and obtuse angles alike
    ang = np.empty(faces.shape, dtype=np.float64)
    ang[:, 0] = np.arctan2(ln, -np.einsum("ij,ij->i", e01, e20))
    ang[:, 1] = np.arctan2(ln, -np.einsum("ij,ij->i", e12, e01))
    ang[:, 2] = np.arctan2(ln, -np.einsum("ij,ij->i", e20, e12))
    return fu, ang


def degrees(ids, count: int) -> np.ndarray:
    """``np.bincount(ids, minlength=count)`` by blocks (no int64 copy of ``ids`` whole)."""
    deg = np.zeros(count, dtype=np.int64)
    for s, e in blocks(ids.size, 16):
        deg += np.bincount(ids[s:e], minlength=count)
    return deg


def _accumulate(pos, faces, labels, count: int) -> list:
    """Three arrays of ``count``: per label, the sum over its corners (in corner order) of angle x unit face
    normal. ``labels``: a flat array of one label per corner, or None for the vertex ids."""
    out = [np.zeros(count) for _ in range(3)]
    for s, e in blocks(faces.shape[0]):
        fc = np.asarray(faces[s:e], dtype=np.int64)
        fu, ang = face_geometry(pos, fc)
        lab = fc.ravel() if labels is None else labels[3 * s:3 * e]
        angf = ang.ravel()
        for c in range(3):
            np.add.at(out[c], lab, angf * np.repeat(fu[:, c], 3))
    return out


def vertex_normals(pos, faces) -> np.ndarray:
    """Smooth per-vertex normals (n x 3 float64): angle-weighted mean of the adjacent face
    normals."""
    return normalize_rows(np.stack(_accumulate(pos, faces, None, pos.shape[0]), axis=1))


def weld(pos) -> tuple[np.ndarray, int]:
    """Ids that are equal exactly where positions are equal (-0.0 == 0.0), and their count.
    Works in the positions' own dtype (float32 equality is float64 equality of the values)."""
    p = np.asarray(pos) + pos.dtype.type(0.0)
    order = np.lexsort((p[:, 2], p[:, 1], p[:, 0]))
    if len(p) == 0:
        return np.zeros(0, np.int64), 0
    new = np.ones(len(p), dtype=bool)
    sp = p[order]
    del p
    new[1:] = (sp[1:] != sp[:-1]).any(axis=1)
    del sp
    it = index_dtype(len(new))
    gid = np.cumsum(new, dtype=it) - 1
    wid = np.empty(len(new), dtype=it)
    wid[order] = gid
    return wid, int(gid[-1]) + 1


def group_by_vertex(w, count: int):
    """Corner ids grouped by vertex (a counting sort of ``w``, the vertex of every corner):
    ``(order, starts)``, the corners of vertex v being ``order[starts[v]:starts[v + 1]]``
    (ascending). 4 or 8 bytes per corner, no int64 copy of ``w``."""
    it = index_dtype(w.size + 1)
    starts = np.zeros(count + 1, dtype=it)
    np.cumsum(degrees(w, count), out=starts[1:])
    fill = starts[:-1].copy()
    order = np.empty(w.size, dtype=it)
    for s, e in blocks(w.size, 4):
        wb = np.asarray(w[s:e], dtype=np.int64)
        o = np.argsort(wb, kind="stable")
        ws = wb[o]
        del wb
        run = np.flatnonzero(np.concatenate([[True], ws[1:] != ws[:-1]]))
        size = np.diff(np.append(run, ws.size))
        occ = np.arange(ws.size) - np.repeat(run, size)
        order[fill[ws] + occ] = s + o
        fill[ws[run]] += size.astype(it)
    return order, starts


def vertex_ranges(starts, corners_per_range: int) -> list:
    """Vertex ranges [v0, v1) holding about ``corners_per_range`` corners each."""
    cuts = np.searchsorted(starts, np.arange(corners_per_range, int(starts[-1]),
                                             corners_per_range))
    edges = np.unique(np.concatenate([[0], cuts, [starts.size - 1]]))
    return list(zip(edges[:-1].tolist(), edges[1:].tolist()))


class _Corners:
    """The welded vertex of every corner (``faces.flat`` through ``wid``), and the corners of a
    range of welded vertices."""

    def __init__(self, faces, wid, nw: int):
        self.m = faces.shape[0]
        it = index_dtype(max(nw, 3 * self.m) + 1)
        if wid is None:                      # no two vertices share a position
            self.w = np.ascontiguousarray(faces, dtype=it).reshape(-1)
        else:
            self.w = np.empty(3 * self.m, dtype=it)
            for s, e in blocks(self.m):
                self.w[3 * s:3 * e] = wid[np.asarray(faces[s:e], dtype=np.int64)].ravel()
        self.nw = nw
        self.order, self.starts = group_by_vertex(self.w, nw)

    def ranges(self, corners_per_range: int):
        return vertex_ranges(self.starts, corners_per_range)

    def at(self, v0: int, v1: int):
        """(corner ids, their welded vertex, next and previous welded vertex)."""
        w = self.w
        c = self.order[self.starts[v0]:self.starts[v1]].astype(np.int64)
        f3 = c - c % 3
        nxt = w[f3 + (c + 1) % 3].astype(np.int64)
        prv = w[f3 + (c + 2) % 3].astype(np.int64)
        return c, w[c].astype(np.int64), nxt, prv


def _groups_at(pos, faces, corners, v0: int, v1: int, cos_thr: float):
    """The corner groups at welded vertices [v0, v1): (corner ids, local group of each,
    number of groups). Two corners at a vertex join when their faces share a manifold edge
    there (exactly two faces on it) that is smooth (unit normals' dot >= ``cos_thr``)."""
    c, v, nxt, prv = corners.at(v0, v1)
    k = c.size
    if k == 0:
        return c, c, 0
    # the half-edges at each corner's vertex, keyed by (vertex, other end): an edge of
    # exactly two faces is manifold; its two corners here join when it is smooth
    nw = corners.nw
    key = np.concatenate([v * nw + nxt, v * nw + prv])
    del nxt, prv
    order = np.argsort(key, kind="stable")
    ks = key[order]
    del key
    start = np.ones(ks.size, dtype=bool)
    start[1:] = ks[1:] != ks[:-1]
    gstart = np.flatnonzero(start)
    gsize = np.diff(np.append(gstart, ks.size))
    del ks, start
    pair = gstart[gsize == 2]
    j1, j2 = order[pair] % k, order[pair + 1] % k
    del order, gstart, gsize, pair
    fu, _ = face_geometry(pos, np.asarray(faces[c // 3], dtype=np.int64), angles=False)
    smooth = np.einsum("ij,ij->i", fu[j1], fu[j2]) >= cos_thr
    del fu
    j1, j2 = j1[smooth], j2[smooth]
    graph = csr_matrix((np.ones(j1.size, dtype=np.int8), (j1, j2)), shape=(k, k))
    ncl, lab = connected_components(graph, directed=False)
    del graph, j1, j2
    return c, lab, ncl


def crease_normals(pos, faces, angle_deg: float = CREASE_ANGLE_DEG, keep_vertices: bool = True):
    """Normals that are smooth across flat edges and split at sharp ones.

    Corners (face, vertex) meeting at one position are joined when their faces share an edge
    whose dihedral angle is below ``angle_deg`` (an edge used by exactly two faces; edges of
    three or more faces are sharp). Each connected group of corners becomes one vertex with the
    angle-weighted mean normal of its faces. Positions are compared exactly, so a triangle soup
    (STL) and vertices split only for UV seams smooth as one surface.

    ``keep_vertices``: output vertices keep the source vertices apart (needed when they carry
    UVs or colours); False merges corners by position and normal group only (a triangle soup
    then becomes an indexed mesh).

    A group only ever holds corners of one welded position, so the groups are found one range
    of positions at a time (each a small graph), numbered in the order of their first corner.

    ``faces`` may be handed over as a one-element list: the function then holds the only
    reference and frees the array as soon as it is done with it (before the output normals
    are allocated).

    Returns ``(src, normals, faces)``: ``src`` the source vertex of each output vertex (vertices
    are duplicated where a crease passes), unit ``normals`` (k x 3 float32) and the re-indexed
    faces (m x 3 uint32 or int64).
    """
    if isinstance(faces, list):
        faces = faces.pop()
    m = faces.shape[0]
    wid, nw = weld(pos)
    if nw == pos.shape[0]:
        wid = None                           # every position distinct: faces are welded ids
    corners = _Corners(faces, wid, nw)
    del wid
    cos_thr = np.cos(np.radians(angle_deg))
    ldt = np.uint32 if 3 * m < 2**32 else np.int64
    labels = np.empty(3 * m, dtype=ldt)
    cdt = index_dtype(3 * m)
    firsts, lasts = [], []
    single = True                            # every group holds one source vertex
    total = 0
    for v0, v1 in corners.ranges(CHUNK):
        c, lab, ncl = _groups_at(pos, faces, corners, v0, v1, cos_thr)
        if c.size == 0:
            continue
        first = np.full(ncl, 3 * m, dtype=np.int64)
        np.minimum.at(first, lab, c)
        last = np.full(ncl, -1, dtype=np.int64)
        np.maximum.at(last, lab, c)
        if single and keep_vertices:
            src_c = _flat_faces(faces, c)
            lo = np.full(ncl, np.iinfo(np.int64).max)
            hi = np.full(ncl, -1, dtype=np.int64)
            np.minimum.at(lo, lab, src_c)
            np.maximum.at(hi, lab, src_c)
            single = bool((lo == hi).all())
        labels[c] = lab + total
        firsts.append(first.astype(cdt))
        lasts.append(last.astype(cdt))
        total += ncl
        del c, lab
    del corners
    first = np.concatenate(firsts)
    last = np.concatenate(lasts)
    del firsts, lasts
    # number the groups by their first corner (what a graph search from corner 0 up gives)
    perm = np.argsort(first, kind="stable")
    rank = np.empty(total, dtype=ldt)
    rank[perm] = np.arange(total, dtype=ldt)
    last = last[perm]
    del perm, first
    for s, e in blocks(3 * m, 4):
        labels[s:e] = rank[labels[s:e]]
    del rank

    cn = _accumulate(pos, faces, labels, total)
    if not keep_vertices or single:
        first, inverse = last, labels     # some corner of each group: its last
        glab = None                       # group k is output vertex k
    else:
        # np.unique(vkey, return_index, return_inverse) without its memory: a stable sort
        vkey = _flat_faces(faces) * np.int64(total) + labels
        order = np.argsort(vkey, kind="stable")
        sk = vkey[order]
        del vkey
        new = np.ones(sk.size, dtype=bool)
        new[1:] = sk[1:] != sk[:-1]
        del sk
        first = order[new]
        inverse = np.empty(3 * m, dtype=ldt)
        inverse[order] = np.cumsum(new, dtype=np.int64) - 1
        del order, new
        glab = labels[first]
        del labels
    del last

    def unit(s, e):
        return normalize_rows(np.stack([c[s:e] if glab is None else c[glab[s:e]] for c in cn],
                                       axis=1))

    # a group whose faces cancel out (very rare) takes its first face's normal: found (and
    # those face normals computed) now, so that the faces can go before the normals are made
    fix = []
    for s, e in blocks(first.size):
        zero = np.flatnonzero(~(np.abs(unit(s, e)).sum(axis=1) > 0))
        if zero.size:
            fz = np.asarray(first[s:e][zero], dtype=np.int64) // 3
            fix.append((s + zero, face_geometry(pos, np.asarray(faces[fz], dtype=np.int64),
                                                angles=False)[0]))
    src = _flat_faces(faces, first).astype(index_dtype(pos.shape[0]))
    del faces, first
    normals = np.empty((src.size, 3), dtype=np.float32)
    for s, e in blocks(src.size):
        normals[s:e] = unit(s, e)
    for rows, fu in fix:
        normals[rows] = fu
    del cn
    return src, normals, inverse.reshape(m, 3)


def _flat_faces(faces, corners=None) -> np.ndarray:
    """``faces.ravel()[corners]`` as int64 without copying a strided ``faces`` whole."""
    if corners is None:
        return np.asarray(faces, dtype=np.int64).reshape(-1)
    out = np.empty(len(corners), dtype=np.int64)
    for s, e in blocks(len(corners)):
        c = np.asarray(corners[s:e], dtype=np.int64)
        out[s:e] = faces[c // 3, c % 3]
    return out
