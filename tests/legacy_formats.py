"""The PLY and STL readers before the memory-lean loader (issue 14), frozen
(pixelview/scene/trimesh_formats.py at 8788cb0: everything through trimesh; finalize is the frozen
one of tests/legacy_mesh.py): the oracle that tests/test_loader_memory.py runs live beside the
current readers. Not imported by pixelview. The original docstring follows.

PLY and STL via trimesh's parsers (``trimesh.exchange.ply.load_ply``, ``stl.load_stl``).

trimesh is called on the bytes already read, without a resolver, so it opens no other file (a PLY
``TextureFile`` comment is not followed). What it gets wrong is fixed here:

- a PLY whose faces are a ``tristrips`` element (e.g. ``igea.ply``) comes back from trimesh as a
  point cloud: the strips are decoded here (``-1`` restarts a strip; the degenerate triangles
  that join strips are dropped silently);
- PLY polygons with more than three corners are fan-triangulated;
- 8-bit vertex colours are taken as sRGB and decoded to linear; face colours become the material
  colour when uniform, else per-corner vertex colours;
- STL facet normals are not used as vertex normals: the triangle soup is welded by exact position
  and normals are computed with crease splitting (flat facets on a CAD part, smooth on a scan).
"""

from __future__ import annotations

import io

import numpy as np

from legacy_mesh import MeshPart, fan_triangulate, finalize, srgb_to_linear
from pixelview.scene.model import Material

#: PLY element names that hold triangle strips
PLY_STRIP_ELEMENTS = ("tristrips", "tristrip", "triangle_strips")


def read_ply(ctx, data: bytes) -> list:
    from trimesh.exchange.ply import load_ply

    kw = load_ply(io.BytesIO(data), resolver=None, fix_texture=False, skip_materials=True)
    verts = kw.get("vertices")
    if verts is None or len(verts) == 0:
        return []
    verts = np.asarray(verts, dtype=np.float64).reshape(-1, 3)
    faces = kw.get("faces")
    raw = (kw.get("metadata") or {}).get("_ply_raw") or {}
    if faces is None or len(faces) == 0:
        faces = _strips_from_raw(raw)
        if faces is None:
            ctx.warn(f"PLY holds {len(verts)} points and no faces; skipped")
            return []
    faces = np.asarray(faces)
    if faces.dtype == object:
        faces = np.concatenate([fan_triangulate(np.asarray(f, dtype=np.int64).reshape(1, -1))
                                for f in faces]) if len(faces) else np.zeros((0, 3), np.int64)
    faces = fan_triangulate(faces.astype(np.int64))
    normals = kw.get("vertex_normals")
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        if normals.shape != verts.shape:
            normals = None
    uvs = None
    visual = kw.get("visual")
    if visual is not None and getattr(visual, "uv", None) is not None:
        uvs = np.asarray(visual.uv, dtype=np.float64)
        if uvs.ndim != 2 or uvs.shape[0] != len(verts):
            uvs = None
        else:
            uvs = uvs[:, :2]
    colors = kw.get("vertex_colors")
    colors = None if colors is None else srgb_to_linear(np.asarray(colors), len(verts))
    part = MeshPart(name=ctx.path.stem, positions=verts, faces=faces, transform=np.eye(4),
                    cull_if_closed=True,
                    material=Material(name="default"), normals=normals, uvs=uvs, colors=colors)
    fc = kw.get("face_colors")
    if fc is not None and colors is None:
        _apply_face_colors(ctx, part, np.asarray(fc))
    item = finalize(part, ctx)
    return [] if item is None else [item]


def _strips_from_raw(raw: dict):
    for key in PLY_STRIP_ELEMENTS:
        el = raw.get(key)
        if not isinstance(el, dict):
            continue
        data = el.get("data")
        strips = []
        try:
            names = data.dtype.names or ()
            for name in names:
                col = data[name]
                for row in col:
                    # trimesh stores a list property as (count, values) or as values
                    vals = row[1] if isinstance(row, (tuple, np.void)) and len(row) == 2 else row
                    strips.append(np.asarray(vals, dtype=np.int64).ravel())
                break
        except (AttributeError, TypeError, ValueError, IndexError):
            return None
        if strips:
            return strips_to_triangles(np.concatenate(strips))
    return None


def strips_to_triangles(idx: np.ndarray) -> np.ndarray:
    """Triangle strips separated by ``-1`` -> m x 3 triangles, winding alternating per strip,
    degenerate (repeated-index) triangles dropped."""
    idx = np.asarray(idx, dtype=np.int64).ravel()
    cut = np.flatnonzero(idx < 0)
    bounds = np.concatenate([[-1], cut, [idx.size]])
    out = []
    for s, e in zip(bounds[:-1] + 1, bounds[1:]):
        run = idx[s:e]
        if run.size < 3:
            continue
        odd = (np.arange(run.size - 2) % 2).astype(bool)
        a, b, c = run[:-2], run[1:-1], run[2:]
        out.append(np.stack([np.where(odd, b, a), np.where(odd, a, b), c], axis=1))
    if not out:
        return np.zeros((0, 3), dtype=np.int64)
    tri = np.concatenate(out)
    ok = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    return tri[ok]


def read_stl(ctx, data: bytes) -> list:
    from trimesh.exchange.stl import load_stl

    if len(data) >= 84 and data[:5].lower() != b"solid":
        count = int.from_bytes(data[80:84], "little")
        need = 84 + 50 * count
        if len(data) < need:
            ctx.fail(f"truncated binary STL: header says {count} triangles ({need} bytes), "
                     f"file has {len(data)} bytes")
    elif len(data) < 84 and data[:5].lower() != b"solid":
        ctx.fail(f"not an STL file ({len(data)} bytes, shorter than a binary STL header)")
    kw = load_stl(io.BytesIO(data))
    parts = kw if isinstance(kw, list) else [kw]
    items = []
    for i, k in enumerate(parts):
        if not isinstance(k, dict) or k.get("vertices") is None:
            continue
        verts = np.asarray(k["vertices"], dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(k.get("faces"), dtype=np.int64).reshape(-1, 3)
        name = ctx.path.stem if len(parts) == 1 else f"{ctx.path.stem} {i}"
        part = MeshPart(name=name, positions=verts, faces=faces, transform=np.eye(4),
                        cull_if_closed=True,
                        material=Material(name="default"))
        item = finalize(part, ctx)
        if item is not None:
            items.append(item)
    return items


def _apply_face_colors(ctx, part: MeshPart, fc: np.ndarray) -> None:
    lin = srgb_to_linear(fc, part.faces.shape[0])
    if lin is None:
        return
    n = part.positions.shape[0]
    ok = ((part.faces >= 0) & (part.faces < n)).all(axis=1)
    if not ok.all():
        ctx.warn(f"mesh '{part.name}': dropped {int((~ok).sum())} of {ok.size} triangles with "
                 f"vertex indices out of range (0..{n - 1})")
        part.faces, lin = part.faces[ok], lin[ok]
    m = part.faces.shape[0]
    if np.all(lin == lin[0]):
        part.material = Material(name="default", base_color=tuple(float(x) for x in lin[0]))
        return
    # per-corner colours: every face gets its own three vertices
    part.positions = part.positions[part.faces.ravel()]
    if part.normals is not None:
        part.normals = part.normals[part.faces.ravel()]
    if part.uvs is not None:
        part.uvs = part.uvs[part.faces.ravel()]
    part.colors = np.repeat(lin, 3, axis=0)
    part.faces = np.arange(3 * m, dtype=np.int64).reshape(m, 3)
