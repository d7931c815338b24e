"""From raw triangles to a clean :class:`~pixelview.scene.model.DrawItem`.

Every reader (glTF, OBJ, PLY/STL) produces :class:`MeshPart` objects in float64; :func:`finalize`
applies the same cleanup to all of them:

1. triangles with an index outside ``0..n-1`` are dropped (counted);
2. triangles touching a NaN/Inf vertex are dropped (counted);
   so are triangles touching a vertex beyond :data:`MAX_COORDINATE` (counted);
3. zero-area triangles are dropped (counted): repeated indices, or corners so nearly collinear
   that ``|e1 x e2| <= 1e-10 |e1| |e2|``;
4. vertices no triangle uses are removed (not a warning: they never render);
5. normals: the file's, where present and usable (a zero or NaN normal is replaced by the
   angle-weighted average of the face normals at that vertex, counted); otherwise computed by
   :func:`crease_normals` (smooth across edges flatter than :data:`CREASE_ANGLE_DEG`, split at
   sharper ones);
6. vertices are re-centred on their bounding-box centre in float64 and only then cast to float32;
   the centre is folded into the float64 transform.

Memory (issue 14): positions stay in the dtype the reader gave (a float32 view of a PLY's
records is never copied to float64 as a whole), faces in theirs until the one compact copy of
the kept ones; every step works on blocks of :data:`~.normals.CHUNK` faces, and the normals and
the culling check live in :mod:`.normals` and :mod:`.closed`. The output is bit-identical to
the whole-array code this replaced (``tests/legacy_mesh.py``).
"""

from __future__ import annotations

import dataclasses

from dataclasses import dataclass

import numpy as np
from ..color import srgb_decode
from .closed import bounds, closed_outward
from .model import DrawItem, Material, MorphTargets, SkinWeights
from .normals import (CREASE_ANGLE_DEG, blocks, crease_normals, gather, index_dtype,
                      vertex_normals, weld, zero_area)

__all__ = ["MAX_COORDINATE", "CREASE_ANGLE_DEG", "MeshPart", "finalize", "world_boxes",
           "closed_outward", "crease_normals", "vertex_normals", "weld", "fan_triangulate",
           "srgb_to_linear"]

#: Largest coordinate magnitude accepted, in model units, for a vertex (in its mesh's frame)
#: and for an item's world bounds. 1e12 holds Earth-centred coordinates in millimetres (6.4e9)
#: with room to spare; beyond it the chain's float32 values overflow (a light's intensity is
#: scaled by the squared scene radius: (1e20)^2 is past float32's 3.4e38) and a model framed
#: with such an outlier shrinks below a pixel. Vertices beyond it are treated like NaN ones.
MAX_COORDINATE = 1e12

#: MeshPart fields indexed by vertex that the cleanup carries along
VERTEX_EXTRAS = ("skin_joints", "skin_weights", "morph_positions", "morph_normals")


@dataclass
class MeshPart:
    """A reader's output: one mesh, one material, positions (local) and a transform."""

    name: str
    positions: np.ndarray            # n x 3 float64 or float32 (a strided view will do)
    faces: np.ndarray                # m x 3 any integer dtype (may still hold bad indices)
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
    pos = np.asarray(part.positions)
    if pos.dtype not in (np.float32, np.float64) or not pos.dtype.isnative:
        pos = pos.astype(np.float64)
    pos = pos.reshape(-1, 3)
    n = pos.shape[0]
    faces = np.asarray(part.faces)
    if faces.dtype.kind not in "iu":
        faces = faces.astype(np.int64)
    faces = faces.reshape(-1, 3)
    m0 = faces.shape[0]
    if m0 == 0 or n == 0:
        ctx.warn(f"{label}: no triangles, skipped")
        return None

    drop, counts, finite, far = _dropped(pos, faces)
    if counts[1]:
        ctx.warn(f"{label}: dropped {counts[1]} of {m0} triangles with vertex indices out "
                 f"of range (0..{n - 1})")
    if counts[2]:
        ctx.warn(f"{label}: dropped {counts[2]} triangles touching "
                 f"{int((~finite).sum())} NaN/Inf vertices")
    if counts[3]:
        big = float(np.abs(gather(pos, far)).max())
        ctx.warn(f"{label}: dropped {counts[3]} triangles touching "
                 f"{int(far.sum())} vertices beyond the coordinate range "
                 f"(|x| <= {MAX_COORDINATE:.0e}; largest {big:.3g})")
    if counts[4]:
        ctx.warn(f"{label}: dropped {counts[4]} zero-area triangles")
    del finite, far
    if counts[0] == 0:
        ctx.warn(f"{label}: no triangles left after cleanup, skipped")
        return None

    # compact: keep only referenced vertices, in their original order. The faces are copied
    # (one contiguous array of the smallest index type) only when some were dropped or the
    # vertices renumbered; else they stay what the reader gave (a view of the file's bytes)
    it = index_dtype(n)
    kept = np.flatnonzero(~drop) if drop is not None else None
    del drop
    used = np.zeros(n, dtype=bool)
    for s, e in blocks(counts[0]):
        used[_rows(faces, kept, s, e)] = True
    keep = None if used.all() else np.flatnonzero(used)
    del used
    if keep is not None or kept is not None:
        remap = None
        if keep is not None:
            remap = np.full(n, -1, dtype=it)
            remap[keep] = np.arange(keep.size, dtype=it)
        out = np.empty((counts[0], 3), dtype=it)
        for s, e in blocks(counts[0]):
            fc = _rows(faces, kept, s, e)
            out[s:e] = fc if remap is None else remap[fc]
        faces = out
        del out, remap
    del kept
    if keep is not None:
        pos = pos[keep]
    normals = _take(part.normals, keep, 3)
    uvs = _take(part.uvs, keep, 2)
    colors = _take(part.colors, keep, 4)
    own_colors = keep is not None          # _take copied them
    extra = {k: None if getattr(part, k) is None else np.asarray(getattr(part, k))
             if keep is None else np.asarray(getattr(part, k))[keep] for k in VERTEX_EXTRAS}
    del keep

    # normals
    if normals is not None:
        normals = _file_normals(ctx, label, pos, faces, normals)
    if normals is None:
        if hasattr(ctx, "step"):
            ctx.step("normals", label)
        handed = [faces]                  # crease_normals frees them once it is done
        del faces
        src, normals, faces = crease_normals(pos, handed,
                                             keep_vertices=uvs is not None or colors is not None)
        pos = pos[src]
        uvs = None if uvs is None else uvs[src]
        colors = None if colors is None else np.asarray(colors, dtype=np.float64)[src]
        own_colors = True
        extra = {k: None if v is None else v[src] for k, v in extra.items()}
        del src

    if uvs is not None:
        uvs = np.asarray(uvs, dtype=np.float64)
        if not np.isfinite(uvs).all():
            ctx.warn(f"{label}: {int((~np.isfinite(uvs)).any(axis=1).sum())} NaN/Inf UVs set "
                     "to 0")
            uvs = np.where(np.isfinite(uvs), uvs, 0.0)
    if colors is not None:
        # NaN -> 1, clamped to 0..1, in place where the array is this function's own copy
        fresh = own_colors or np.asarray(colors).dtype != np.float64
        colors = np.asarray(colors, dtype=np.float64)
        colors = colors if fresh else colors.copy()
        np.nan_to_num(colors, nan=1.0, copy=False)
        np.clip(colors, 0.0, 1.0, out=colors)

    lo, hi = bounds(pos)
    material = part.material
    if part.cull_if_closed and material.double_sided and closed_outward(pos, faces, (lo, hi)):
        material = dataclasses.replace(material, double_sided=False)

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
    out_pos = np.empty((pos.shape[0], 3), dtype=np.float32)
    for s, e in blocks(pos.shape[0]):
        out_pos[s:e] = gather(pos, slice(s, e)) - centre
    del pos
    return DrawItem(
        skin=skin, morph=morph,
        name=part.name,
        positions=out_pos,
        normals=np.ascontiguousarray(normals, dtype=np.float32),
        indices=_uint32(faces),
        transform=transform,
        material=material,
        uvs=None if uvs is None else np.ascontiguousarray(uvs.astype(np.float32)),
        colors=None if colors is None else np.ascontiguousarray(colors.astype(np.float32)),
    )


def _rows(faces, kept, s: int, e: int) -> np.ndarray:
    """Rows ``s:e`` of the kept faces (``kept``: their row numbers, or None for all), int64."""
    rows = faces[s:e] if kept is None else faces[kept[s:e]]
    return np.asarray(rows, dtype=np.int64)


def _dropped(pos, faces):
    """Which faces the cleanup drops and why, in one pass over blocks of faces: ``(drop mask
    or None, counts, finite, far)``; ``counts`` = [kept, bad index, NaN/Inf, too far,
    zero area], each face counted under the first reason that applies (the order of the
    steps in the module docstring)."""
    n, m = pos.shape[0], faces.shape[0]
    finite = np.empty(n, dtype=bool)
    far = np.zeros(n, dtype=bool)
    for s, e in blocks(n):
        p = gather(pos, slice(s, e))
        ok = np.isfinite(p).all(axis=1)
        finite[s:e] = ok
        far[s:e] = ok & ~(np.abs(np.where(ok[:, None], p, 0.0)) <= MAX_COORDINATE).all(axis=1)
    any_bad, any_far = not finite.all(), bool(far.any())
    counts = [0, 0, 0, 0, 0]
    drop = np.zeros(m, dtype=bool)
    for s, e in blocks(m):
        fc = np.asarray(faces[s:e], dtype=np.int64)
        why = np.zeros(e - s, dtype=np.uint8)
        bad = (fc < 0).any(axis=1) | (fc >= n).any(axis=1)
        why[bad] = 1
        if bad.any():
            fc = np.where(bad[:, None], 0, fc)
        if any_bad:
            why[(why == 0) & ~finite[fc].all(axis=1)] = 2
        if any_far:
            why[(why == 0) & far[fc].any(axis=1)] = 3
        rest = np.flatnonzero(why == 0)
        why[rest[zero_area(pos, fc[rest])]] = 4
        for r in range(1, 5):
            counts[r] += int(np.count_nonzero(why == r))
        drop[s:e] = why > 0
    counts[0] = m - sum(counts[1:])
    return (drop if counts[0] < m else None), counts, finite, far


def _file_normals(ctx, label, pos, faces, normals):
    """The reader's normals, unit length, as float32; zero / NaN ones repaired (smooth
    normals); None when none is usable."""
    n = normals.shape[0]
    out = np.empty((n, 3), dtype=np.float32)
    ok = np.empty(n, dtype=bool)
    for s, e in blocks(n):
        v = np.asarray(normals[s:e], dtype=np.float64)
        length = np.linalg.norm(v, axis=1)
        good = np.isfinite(length) & (length > 1e-12)
        ok[s:e] = good
        out[s:e] = np.where(good[:, None], v / np.where(good, length, 1.0)[:, None], 0.0)
    if ok.all():
        return out
    if not ok.any():
        ctx.warn(f"{label}: all {ok.size} normals zero/NaN, recomputed")
        return None             # all unusable: compute as if absent
    smooth = vertex_normals(pos, faces)
    out[~ok] = smooth[~ok]
    ctx.warn(f"{label}: repaired {int((~ok).sum())} zero/NaN normals")
    return out


def _uint32(faces) -> np.ndarray:
    if faces.dtype == np.uint32 and faces.flags.c_contiguous:
        return faces
    out = np.empty(faces.shape, dtype=np.uint32)
    for s, e in blocks(faces.shape[0]):
        out[s:e] = faces[s:e]
    return out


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


def _take(a, keep, width):
    if a is None:
        return None
    a = np.asarray(a).reshape(-1, width)
    return a if keep is None else a[keep]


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
    linear float RGBA (alpha kept linear), or None when the shape does not fit ``n``. Decoded
    a block of rows at a time into the output (the same operations on every value as on the
    whole array: no float64 temporaries of every colour)."""
    if c.ndim != 2 or c.shape[0] != n or c.shape[1] not in (3, 4):
        return None
    scale = c.dtype.kind in "iu"
    if not scale:
        for s, e in blocks(n):
            if np.nanmax(c[s:e].astype(np.float64), initial=0) > 1.0:
                scale = True
                break
    out = np.empty((n, 4))
    for s, e in blocks(n):
        f = c[s:e].astype(np.float64)
        if scale:
            f = f / 255.0
        f = np.nan_to_num(f, nan=1.0)
        out[s:e, :3] = srgb_decode(f[:, :3])
        out[s:e, 3:] = np.clip(f[:, 3:4], 0, 1) if c.shape[1] == 4 else 1.0
    return out
