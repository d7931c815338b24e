"""PLY and STL: the common binary layouts read here in bounded memory, the rest via trimesh's
parsers (``trimesh.exchange.ply.load_ply``, ``stl.load_stl``).

Memory (issue 14): a binary PLY of a vertex and a face element (:mod:`.ply_binary`) is taken
as structured views of the file's bytes, copied once into compact native arrays, and the bytes
are let go; a binary STL's 50-byte records are a structured view whose corners are welded
(:func:`weld_soup`) before the bytes are let go. Both give exactly what trimesh's path gave.
ASCII PLY / STL and unusual binary layouts stay on trimesh's path (files of that size are
binary in practice).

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

from ..mesh import MAX_COORDINATE, MeshPart, fan_triangulate, finalize, srgb_to_linear
from ..normals import blocks
from ..model import Material
from .ply_binary import STRIP_ELEMENTS, read_views, strips_to_triangles
from .stl_ascii import read_soup



def read_ply(ctx, data: bytes) -> list:
    kw = read_views(data)          # the common layouts: views of ``data`` or parsed blocks
    if kw is not None:
        # compact native copies of what is used; then the file's bytes can go
        kw = {k: None if v is None else _own(v) for k, v in kw.items()}
        del data
    else:
        from trimesh.exchange.ply import load_ply  # heavy: trimesh

        kw = load_ply(io.BytesIO(data), resolver=None, fix_texture=False, skip_materials=True)
    verts = kw.get("vertices")
    if verts is None or len(verts) == 0:
        return []
    verts = np.asarray(verts)
    verts = (verts if verts.dtype.kind == "f" else verts.astype(np.float64)).reshape(-1, 3)
    faces = kw.get("faces")
    raw = (kw.get("metadata") or {}).get("_ply_raw") or {}
    if faces is None or len(faces) == 0:
        faces = kw["strip_faces"] if "strip_faces" in kw else _strips_from_raw(raw)
        if faces is None:
            ctx.warn(f"PLY holds {len(verts)} points and no faces; skipped")
            return []
    faces = np.asarray(faces)
    if faces.dtype == object:
        faces = np.concatenate([fan_triangulate(np.asarray(f, dtype=np.int64).reshape(1, -1))
                                for f in faces]) if len(faces) else np.zeros((0, 3), np.int64)
    faces = fan_triangulate(faces if faces.dtype.kind in "iu" else faces.astype(np.int64))
    normals = kw.get("vertex_normals")
    if normals is not None:
        normals = np.asarray(normals)
        if normals.shape != verts.shape:
            normals = None
    uvs = kw.get("uvs")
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


def _own(v: np.ndarray) -> np.ndarray:
    """``v`` as a native, C-ordered array that holds its own memory (a copy of a view)."""
    dt = v.dtype.newbyteorder("=")
    if v.base is None and v.dtype == dt and v.flags.c_contiguous:
        return v
    return np.array(v, dt, order="C")


def _strips_from_raw(raw: dict):
    for key in STRIP_ELEMENTS:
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


def read_stl(ctx, data: bytes) -> list:
    from trimesh.exchange.stl import load_stl  # heavy: trimesh

    if len(data) >= 84 and data[:5].lower() != b"solid":
        count = int.from_bytes(data[80:84], "little")
        need = 84 + 50 * count
        if len(data) < need:
            ctx.fail(f"truncated binary STL: header says {count} triangles ({need} bytes), "
                     f"file has {len(data)} bytes")
    elif len(data) < 84 and data[:5].lower() != b"solid":
        ctx.fail(f"not an STL file ({len(data)} bytes, shorter than a binary STL header)")
    count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else 0
    if count and len(data) == 84 + 50 * count:
        # binary (what trimesh decides from the length too): the 50-byte records as a
        # structured view, the soup welded here, the bytes let go before the cleanup
        tri = np.frombuffer(data, dtype=_STL_RECORD, count=count, offset=84)["vertices"]
        soup = [np.ascontiguousarray(tri, dtype=np.float32).reshape(-1, 3)]
        del data, tri
        verts, faces = weld_soup(soup)
        part = MeshPart(name=ctx.path.stem, positions=verts, faces=faces, transform=np.eye(4),
                        cull_if_closed=True, material=Material(name="default"))
        item = finalize(part, ctx)
        return [] if item is None else [item]
    if not (len(data) >= 84 and len(data) - 84 == 50 * count):   # trimesh's ASCII branch

        soup = read_soup(data)          # the solids, parsed in blocks as trimesh parses them
        if soup is not None:
            del data
            if not len(soup):
                return []               # several solids (or none with corners): no mesh
            verts, faces = weld_soup([soup])
            part = MeshPart(name=ctx.path.stem, positions=verts, faces=faces,
                            transform=np.eye(4), cull_if_closed=True,
                            material=Material(name="default"))
            item = finalize(part, ctx)
            return [] if item is None else [item]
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


_STL_RECORD = np.dtype([("normals", "<f4", (3,)), ("vertices", "<f4", (3, 3)),
                        ("attributes", "<u2")])


def weld_soup(soup):
    """3m x 3 float32 or float64 triangle corners (or a one-element list holding them, which
    lets the function free them) -> (unique positions n x 3, faces m x 3 int32).

    Corners merge where their three coordinates are the same bits (so -0.0 and 0.0 stay
    apart, as they are in the soup), except NaN / Inf corners and corners beyond
    :data:`~.mesh.MAX_COORDINATE`, which each keep a vertex of their own: the cleanup then sees
    and counts exactly the vertices it saw in the soup, and its output does not depend on how
    the vertices are numbered (it only compares positions and walks corners)."""
    if isinstance(soup, list):
        soup = soup.pop()
    m = soup.shape[0] // 3
    bits = soup.view(np.uint32 if soup.dtype.itemsize == 4 else np.uint64)
    keys = [bits[:, 2], bits[:, 1], bits[:, 0]]
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(soup) <= MAX_COORDINATE).all(axis=1)
    if bad.any():                         # each of these its own vertex: a first sort key
        keys.append(np.where(bad, np.arange(1, 3 * m + 1), 0))
    order = np.lexsort(keys)
    del keys
    new = np.ones(3 * m, dtype=bool)
    for s, e in blocks(3 * m - 1):
        new[s + 1:e + 1] = (bits[order[s + 1:e + 1]] != bits[order[s:e]]).any(axis=1)
    if bad.any():
        new |= bad[order]
    del bad
    it = np.int32 if 3 * m < 2**31 else np.int64
    ids = np.empty(3 * m, dtype=it)
    ids[order] = np.cumsum(new, dtype=it) - 1
    verts = soup[order[new]]
    del soup, bits, order, new
    return verts, ids.reshape(m, 3)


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
