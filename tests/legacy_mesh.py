"""The finalize of scene/mesh.py before the memory-lean rewrite (issue 14), frozen as the oracle
of tests/test_loader_memory.py: the new one must give bit-identical arrays and the same warnings.
Not imported by pixelview."""

from __future__ import annotations

import dataclasses

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from pixelview.color import srgb_decode
from pixelview.scene.model import DrawItem, Material, MorphTargets, SkinWeights

#: Largest coordinate magnitude accepted, in model units, for a vertex (in its mesh's frame)
#: and for an item's world bounds. 1e12 holds Earth-centred coordinates in millimetres (6.4e9)
#: with room to spare; beyond it the chain's float32 values overflow (a light's intensity is
#: scaled by the squared scene radius: (1e20)^2 is past float32's 3.4e38) and a model framed
#: with such an outlier shrinks below a pixel. Vertices beyond it are treated like NaN ones.
MAX_COORDINATE = 1e12

#: Dihedral angle above which an edge is sharp: the normals split there (flat shading on each
#: side). 40 degrees keeps a decimated bunny smooth and a CAD part's 45/90 degree edges crisp.
CREASE_ANGLE_DEG = 40.0
#: MeshPart fields indexed by vertex that the cleanup carries along
VERTEX_EXTRAS = ("skin_joints", "skin_weights", "morph_positions", "morph_normals")


@dataclass
class MeshPart:
    """A reader's output: one mesh, one material, float64 positions (local) and a transform."""

    name: str
    positions: np.ndarray            # n x 3 float64
    faces: np.ndarray                # m x 3 int64 (may still hold bad indices)
    transform: np.ndarray            # 4 x 4 float64
    material: Material
    normals: np.ndarray | None = None    # n x 3
    uvs: np.ndarray | None = None        # n x 2, OpenGL convention (v = 0 bottom)
    colors: np.ndarray | None = None     # n x 4 linear RGBA
    # OBJ, PLY and STL carry no double-sided flag: they are drawn double-sided unless the mesh
    # is closed with consistent outward winding (then no back face can ever be seen)
    cull_if_closed: bool = False
    # glTF skinning and morph targets, per vertex (they follow the cleanup's vertex remapping):
    # joints / weights n x k; morph deltas n x T x 3 (vertex axis first)
    skin_joints: np.ndarray | None = None
    skin_weights: np.ndarray | None = None
    morph_positions: np.ndarray | None = None
    morph_normals: np.ndarray | None = None


def finalize(part: MeshPart, ctx) -> DrawItem | None:
    """The cleaned :class:`DrawItem`, or None (with a warning) when no triangle is left."""
    label = f"mesh '{part.name}'"
    if hasattr(ctx, "step"):
        ctx.step("cleaning up", label)
    pos = np.asarray(part.positions, dtype=np.float64).reshape(-1, 3)
    n = pos.shape[0]
    faces = np.asarray(part.faces).reshape(-1, 3)
    if faces.dtype.kind not in "iu":
        faces = faces.astype(np.int64)
    faces = faces.astype(np.int64, copy=False)
    m0 = faces.shape[0]
    if m0 == 0 or n == 0:
        ctx.warn(f"{label}: no triangles, skipped")
        return None

    bad = (faces < 0).any(axis=1) | (faces >= n).any(axis=1)
    if bad.any():
        ctx.warn(f"{label}: dropped {int(bad.sum())} of {m0} triangles with vertex indices out "
                 f"of range (0..{n - 1})")
        faces = faces[~bad]

    finite = np.isfinite(pos).all(axis=1)
    if not finite.all() and faces.size:
        touch = ~finite[faces].all(axis=1)
        if touch.any():
            ctx.warn(f"{label}: dropped {int(touch.sum())} triangles touching "
                     f"{int((~finite).sum())} NaN/Inf vertices")
            faces = faces[~touch]
    far = finite & ~(np.abs(np.where(finite[:, None], pos, 0.0)) <= MAX_COORDINATE).all(axis=1)
    if far.any() and faces.size:
        touch = far[faces].any(axis=1)
        if touch.any():
            big = float(np.abs(pos[far]).max())
            ctx.warn(f"{label}: dropped {int(touch.sum())} triangles touching "
                     f"{int(far.sum())} vertices beyond the coordinate range "
                     f"(|x| <= {MAX_COORDINATE:.0e}; largest {big:.3g})")
            faces = faces[~touch]

    if faces.size:
        degen = _zero_area(pos, faces)
        if degen.any():
            ctx.warn(f"{label}: dropped {int(degen.sum())} zero-area triangles")
            faces = faces[~degen]

    if faces.shape[0] == 0:
        ctx.warn(f"{label}: no triangles left after cleanup, skipped")
        return None

    # compact: keep only referenced vertices, in their original order
    used = np.zeros(n, dtype=bool)
    used[faces] = True
    keep = np.flatnonzero(used)
    remap = np.full(n, -1, dtype=np.int64)
    remap[keep] = np.arange(keep.size)
    faces = remap[faces]
    pos = pos[keep]
    normals = _take(part.normals, keep, 3)
    uvs = _take(part.uvs, keep, 2)
    colors = _take(part.colors, keep, 4)
    extra = {k: None if getattr(part, k) is None else np.asarray(getattr(part, k))[keep]
             for k in VERTEX_EXTRAS}

    # normals
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        length = np.linalg.norm(normals, axis=1)
        ok = np.isfinite(length) & (length > 1e-12)
        normals = np.where(ok[:, None], normals / np.where(ok, length, 1.0)[:, None], 0.0)
        if not ok.all():
            if ok.any():
                smooth = vertex_normals(pos, faces)
                normals[~ok] = smooth[~ok]
                ctx.warn(f"{label}: repaired {int((~ok).sum())} zero/NaN normals")
            else:
                normals = None  # all unusable: compute as if absent
                ctx.warn(f"{label}: all {ok.size} normals zero/NaN, recomputed")
    if normals is None:
        if hasattr(ctx, "step"):
            ctx.step("normals", label)
        src, normals, faces = crease_normals(pos, faces,
                                             keep_vertices=uvs is not None or colors is not None)
        pos = pos[src]
        uvs = None if uvs is None else uvs[src]
        colors = None if colors is None else colors[src]
        extra = {k: None if v is None else v[src] for k, v in extra.items()}

    if uvs is not None:
        uvs = np.asarray(uvs, dtype=np.float64)
        if not np.isfinite(uvs).all():
            ctx.warn(f"{label}: {int((~np.isfinite(uvs)).any(axis=1).sum())} NaN/Inf UVs set "
                     "to 0")
            uvs = np.where(np.isfinite(uvs), uvs, 0.0)
    if colors is not None:
        colors = np.clip(np.nan_to_num(np.asarray(colors, dtype=np.float64), nan=1.0), 0.0, 1.0)

    material = part.material
    if part.cull_if_closed and material.double_sided and closed_outward(pos, faces):
        material = dataclasses.replace(material, double_sided=False)

    lo, hi = pos.min(axis=0), pos.max(axis=0)
    centre = 0.5 * (lo + hi)
    shift = np.eye(4)
    shift[:3, 3] = centre
    transform = np.asarray(part.transform, dtype=np.float64) @ shift
    skin = morph = None
    if extra["skin_joints"] is not None:
        skin = SkinWeights(skin=-1, joints=np.ascontiguousarray(extra["skin_joints"], np.uint16),
                           weights=np.ascontiguousarray(extra["skin_weights"], np.float32))
    if extra["morph_positions"] is not None:
        mn = extra["morph_normals"]
        morph = MorphTargets(
            positions=np.ascontiguousarray(extra["morph_positions"].transpose(1, 0, 2),
                                           np.float32),
            normals=None if mn is None else np.ascontiguousarray(mn.transpose(1, 0, 2),
                                                                 np.float32),
            weights=np.zeros(extra["morph_positions"].shape[1]))
    return DrawItem(
        skin=skin, morph=morph,
        name=part.name,
        positions=np.ascontiguousarray((pos - centre).astype(np.float32)),
        normals=np.ascontiguousarray(normals.astype(np.float32)),
        indices=np.ascontiguousarray(faces.astype(np.uint32)),
        transform=transform,
        material=material,
        uvs=None if uvs is None else np.ascontiguousarray(uvs.astype(np.float32)),
        colors=None if colors is None else np.ascontiguousarray(colors.astype(np.float32)),
    )


def world_boxes(items) -> np.ndarray:
    """n x 2 x 3 float64 world AABBs of ``items`` (``DrawItem.world_bounds`` of each) in one
    batched transform: instances share their arrays, so each array's box is computed once (a
    glTF of 20,000 instances is 20,000 small matrix products in a loop otherwise)."""
    boxes: dict[int, np.ndarray] = {}
    for it in items:
        if id(it.positions) not in boxes:
            p = it.positions
            boxes[id(p)] = np.stack([p.min(axis=0), p.max(axis=0)]).astype(np.float64)
    lohi = np.stack([boxes[id(it.positions)] for it in items])             # n x 2 x 3
    sel = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    corners = np.stack([lohi[:, sel[:, 0], 0], lohi[:, sel[:, 1], 1], lohi[:, sel[:, 2], 2],
                        np.ones((len(items), 8))], axis=2)                   # n x 8 x 4
    mats = np.stack([it.transform for it in items])                         # n x 4 x 4
    world = np.einsum("nij,nkj->nki", mats, corners)[..., :3]              # n x 8 x 3
    out = np.stack([world.min(axis=1), world.max(axis=1)], axis=1)
    for i, it in enumerate(items):
        if getattr(it, "posed_bounds", None) is not None:
            out[i] = it.posed_bounds
    return out


def closed_outward(pos: np.ndarray, faces: np.ndarray) -> bool:
    """True when the triangles (welded within 1e-6 of their extent) form closed surfaces
    with consistent winding (every directed edge once, its reverse once) enclosing a positive
    volume: then culling back faces hides nothing, and the rasteriser does half the work."""
    if faces.shape[0] < 4:
        return False
    # readers' copies of one corner can differ in the last bits (2.7e-16 in an STL): weld on a
    # grid of 1e-6 of the extent (a crack that narrow is invisible, so culling it hides nothing)
    lo = pos.min(axis=0)
    cell = max(float(np.max(pos.max(axis=0) - lo)), 1e-30) * 1e-6
    ids, n = weld(np.rint((pos - lo) / cell))
    f = ids[faces]
    a = np.concatenate([f[:, 0], f[:, 1], f[:, 2]]).astype(np.int64)
    b = np.concatenate([f[:, 1], f[:, 2], f[:, 0]]).astype(np.int64)
    edges = np.sort(a * n + b)
    if np.any(edges[1:] == edges[:-1]):          # a directed edge twice: inconsistent winding
        return False
    if not np.array_equal(edges, np.sort(b * n + a)):   # an edge without its twin: open
        return False
    p0, p1, p2 = pos[faces[:, 0]], pos[faces[:, 1]], pos[faces[:, 2]]
    c = pos.mean(axis=0)
    volume = float(np.sum((p0 - c) * _cross(p1 - c, p2 - c)))
    return volume > 0.0


def _take(a, keep, width):
    if a is None:
        return None
    a = np.asarray(a)
    return a.reshape(-1, width)[keep]


def _cross(a, b):
    """Row-wise cross product of two n x 3 arrays (faster than np.cross for this shape)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _norm(a):
    return np.sqrt(np.einsum("ij,ij->i", a, a))


def _zero_area(pos, faces):
    """Mask of triangles with a repeated index or (numerically) collinear corners."""
    rep = ((faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2])
           | (faces[:, 0] == faces[:, 2]))
    p0 = pos[faces[:, 0]]
    e1 = pos[faces[:, 1]] - p0
    e2 = pos[faces[:, 2]] - p0
    cross = _norm(_cross(e1, e2))
    scale = _norm(e1) * _norm(e2)
    return rep | ~(cross > 1e-10 * scale) | ~np.isfinite(cross)


def _face_geometry(pos, faces):
    """Unit face normals (m x 3) and corner angles (m x 3) in radians."""
    p0, p1, p2 = pos[faces[:, 0]], pos[faces[:, 1]], pos[faces[:, 2]]
    e01, e12, e20 = p1 - p0, p2 - p1, p0 - p2
    fn = _cross(e01, -e20)
    ln = _norm(fn)
    fu = fn / np.where(ln > 0, ln, 1.0)[:, None]
    # |a x b| is twice the triangle's area at every corner: atan2(2A, a.b) is accurate for
    # tiny and obtuse angles alike
    ang = np.empty(faces.shape, dtype=np.float64)
    ang[:, 0] = np.arctan2(ln, -np.einsum("ij,ij->i", e01, e20))
    ang[:, 1] = np.arctan2(ln, -np.einsum("ij,ij->i", e12, e01))
    ang[:, 2] = np.arctan2(ln, -np.einsum("ij,ij->i", e20, e12))
    return fu, ang


def _normalize_rows(v):
    ln = np.linalg.norm(v, axis=1)
    return v / np.where(ln > 0, ln, 1.0)[:, None]


def vertex_normals(pos, faces) -> np.ndarray:
    """Smooth per-vertex normals: angle-weighted mean of the adjacent face normals."""
    fu, ang = _face_geometry(pos, faces)
    flat = faces.ravel()
    w = (ang[:, :, None] * fu[:, None, :]).reshape(-1, 3)
    out = np.stack([np.bincount(flat, weights=w[:, c], minlength=pos.shape[0])
                    for c in range(3)], axis=1)
    return _normalize_rows(out)


def weld(pos) -> tuple[np.ndarray, int]:
    """Ids that are equal exactly where positions are equal (-0.0 == 0.0), and their count."""
    p = np.asarray(pos, dtype=np.float64) + 0.0
    order = np.lexsort((p[:, 2], p[:, 1], p[:, 0]))
    sp = p[order]
    new = np.ones(len(p), dtype=bool)
    new[1:] = (sp[1:] != sp[:-1]).any(axis=1)
    gid = np.cumsum(new) - 1
    wid = np.empty(len(p), dtype=np.int64)
    wid[order] = gid
    return wid, int(gid[-1]) + 1 if len(p) else 0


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

    Returns ``(src, normals, faces)``: ``src`` the source vertex of each output vertex (vertices
    are duplicated where a crease passes), unit ``normals`` (k x 3) and the re-indexed faces.
    """
    m = faces.shape[0]
    fu, ang = _face_geometry(pos, faces)
    wid, nw = weld(pos)
    fw = wid[faces]                                    # m x 3 welded ids
    del wid
    cdt = np.int32 if 3 * m < 2**31 else np.int64      # corner ids (memory: 1.6M tris)

    # every directed edge (slot k -> k+1) of every face, keyed by its unordered welded ends;
    # ``clo``/``chi``: the corner at the edge's lower / higher welded id
    a = fw.ravel()
    b = fw[:, [1, 2, 0]].ravel()
    del fw
    ca = np.arange(3 * m, dtype=cdt)
    cb = ca.reshape(m, 3)[:, [1, 2, 0]].ravel()
    swap = a > b
    key = np.where(swap, b, a) * np.int64(nw) + np.where(swap, a, b)
    del a, b
    clo = np.where(swap, cb, ca)
    chi = np.where(swap, ca, cb)
    del ca, cb, swap
    order = np.argsort(key, kind="stable").astype(cdt)
    ks = key[order]
    del key
    start = np.ones(ks.size, dtype=bool)
    start[1:] = ks[1:] != ks[:-1]
    del ks
    gstart = np.flatnonzero(start)
    del start
    gsize = np.diff(np.append(gstart, 3 * m))
    pair = gstart[gsize == 2]                          # manifold edges
    del gstart, gsize
    e1, e2 = order[pair], order[pair + 1]
    del order, pair
    cos_thr = np.cos(np.radians(angle_deg))
    smooth = np.einsum("ij,ij->i", fu[e1 // 3], fu[e2 // 3]) >= cos_thr
    e1, e2 = e1[smooth], e2[smooth]
    rows = np.concatenate([clo[e1], chi[e1]])
    cols = np.concatenate([clo[e2], chi[e2]])
    del clo, chi, e1, e2, smooth
    graph = csr_matrix((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(3 * m, 3 * m))
    del rows, cols
    ncomp, label = connected_components(graph, directed=False)
    del graph

    angf = ang.ravel()
    cn = np.stack([np.bincount(label, weights=angf * np.repeat(fu[:, c], 3), minlength=ncomp)
                   for c in range(3)], axis=1)
    del angf
    cn = _normalize_rows(cn)

    # output vertex = (source vertex, corner group): keeps UV/colour seams of the source.
    # Usually a group holds corners of one source vertex only, and the group id is the key.
    src_corner = faces.ravel().astype(np.int64)
    rep = np.empty(ncomp, dtype=np.int64)
    rep[label] = np.arange(3 * m, dtype=np.int64)    # some corner of each group
    if not keep_vertices or (src_corner[rep][label] == src_corner).all():
        first, inverse = rep, label
    else:
        vkey = src_corner * np.int64(ncomp) + label
        _, first, inverse = np.unique(vkey, return_index=True, return_inverse=True)
    src = src_corner[first]
    normals = cn[label[first]]
    # a group whose faces cancel out (very rare) takes its first face's normal
    zero = ~(np.abs(normals).sum(axis=1) > 0)
    if zero.any():
        normals[zero] = fu[first[zero] // 3]
    return src, normals, inverse.reshape(m, 3).astype(np.int64, copy=False)


def fan_triangulate(faces: np.ndarray) -> np.ndarray:
    """m x k polygons (k >= 3) -> triangles (0, i, i+1); anything else -> no triangles."""
    if faces.ndim != 2 or faces.shape[1] < 3:
        return np.zeros((0, 3), dtype=np.int64)
    k = faces.shape[1]
    if k == 3:
        return faces
    tris = [faces[:, [0, i, i + 1]] for i in range(1, k - 1)]
    return np.stack(tris, axis=1).reshape(-1, 3)


def srgb_to_linear(c: np.ndarray, n: int):
    """n x 3/4 sRGB colours (uint8, or floats 0..1; floats above 1 read as 0..255) -> n x 4
    linear float RGBA (alpha kept linear), or None when the shape does not fit ``n``."""
    if c.ndim != 2 or c.shape[0] != n or c.shape[1] not in (3, 4):
        return None
    f = c.astype(np.float64)
    if c.dtype.kind in "iu" or np.nanmax(f, initial=0) > 1.0:
        f = f / 255.0
    f = np.nan_to_num(f, nan=1.0)
    lin = srgb_decode(f[:, :3])
    a = np.clip(f[:, 3:4], 0, 1) if c.shape[1] == 4 else np.ones((n, 1))
    return np.hstack([lin, a])
