"""The PLY / STL / OBJ readers as they were before the memory-lean readers of issue 23 item 6,
frozen as the live oracle of tests/test_reader_memory.py (not imported by pixelview).

Every file goes through trimesh's parsers (``load_ply``, ``load_stl``, and for OBJ the clean-up
path of ``scene/obj.py``: no fast path) and through the frozen ``legacy_mesh.finalize``.
:func:`load_legacy` runs ``load_scene`` with these readers in place of the package's, so the
checks, limits and error wording around the reader are the same.

The OBJ clean-up helpers (``_canonical``, ``_careful_text``, ``_trimesh_parse``, the MTL
reading) are imported from ``pixelview.scene.obj``: they are the fallback path there, which
the lean readers do not change (what they would change is what this oracle compares)."""

from __future__ import annotations

import io
import re
from contextlib import contextmanager

import numpy as np

import legacy_mesh as lm
from pixelview.scene.model import Material

PLY_STRIP_ELEMENTS = ("tristrips", "tristrip", "triangle_strips")


def read_ply(ctx, data: bytes) -> list:
    from trimesh.exchange.ply import load_ply

    kw = load_ply(io.BytesIO(data), resolver=None, fix_texture=False, skip_materials=True)
    verts = kw.get("vertices")
    if verts is None or len(verts) == 0:
        return []
    verts = np.asarray(verts)
    verts = (verts if verts.dtype.kind == "f" else verts.astype(np.float64)).reshape(-1, 3)
    faces = kw.get("faces")
    raw = (kw.get("metadata") or {}).get("_ply_raw") or {}
    if faces is None or len(faces) == 0:
        faces = _strips_from_raw(raw)
        if faces is None:
            ctx.warn(f"PLY holds {len(verts)} points and no faces; skipped")
            return []
    faces = np.asarray(faces)
    if faces.dtype == object:
        faces = np.concatenate([lm.fan_triangulate(np.asarray(f, dtype=np.int64).reshape(1, -1))
                                for f in faces]) if len(faces) else np.zeros((0, 3), np.int64)
    faces = lm.fan_triangulate(faces if faces.dtype.kind in "iu" else faces.astype(np.int64))
    normals = kw.get("vertex_normals")
    if normals is not None:
        normals = np.asarray(normals)
        if normals.shape != verts.shape:
            normals = None
    uvs = None
    visual = kw.get("visual")
    if visual is not None and getattr(visual, "uv", None) is not None:
        uvs = np.asarray(visual.uv, dtype=np.float64)
        uvs = None if uvs.ndim != 2 or uvs.shape[0] != len(verts) else uvs[:, :2]
    colors = kw.get("vertex_colors")
    colors = None if colors is None else lm.srgb_to_linear(np.asarray(colors), len(verts))
    part = lm.MeshPart(name=ctx.path.stem, positions=verts, faces=faces, transform=np.eye(4),
                       cull_if_closed=True, material=Material(name="default"),
                       normals=normals, uvs=uvs, colors=colors)
    fc = kw.get("face_colors")
    if fc is not None and colors is None:
        _apply_face_colors(ctx, part, np.asarray(fc))
    item = lm.finalize(part, ctx)
    return [] if item is None else [item]


def _strips_from_raw(raw: dict):
    for key in PLY_STRIP_ELEMENTS:
        el = raw.get(key)
        if not isinstance(el, dict):
            continue
        data = el.get("data")
        strips = []
        try:
            for name in data.dtype.names or ():
                for row in data[name]:
                    vals = row[1] if isinstance(row, (tuple, np.void)) and len(row) == 2 else row
                    strips.append(np.asarray(vals, dtype=np.int64).ravel())
                break
        except (AttributeError, TypeError, ValueError, IndexError):
            return None
        if strips:
            return strips_to_triangles(np.concatenate(strips))
    return None


def strips_to_triangles(idx: np.ndarray) -> np.ndarray:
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


def _apply_face_colors(ctx, part, fc: np.ndarray) -> None:
    lin = lm.srgb_to_linear(fc, part.faces.shape[0])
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
    part.positions = part.positions[part.faces.ravel()]
    if part.normals is not None:
        part.normals = part.normals[part.faces.ravel()]
    if part.uvs is not None:
        part.uvs = part.uvs[part.faces.ravel()]
    part.colors = np.repeat(lin, 3, axis=0)
    part.faces = np.arange(3 * m, dtype=np.int64).reshape(m, 3)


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
        part = lm.MeshPart(name=name, positions=verts, faces=faces, transform=np.eye(4),
                           cull_if_closed=True, material=Material(name="default"))
        item = lm.finalize(part, ctx)
        if item is not None:
            items.append(item)
    return items


def read_obj(ctx, data: bytes) -> list:
    from pixelview.scene import obj
    from pixelview.scene.text import decode_text

    text = decode_text(data).replace("\\\n", " ")
    libs = re.findall(r"(?m)^[ \t]*mtllib[ \t]+([^\n#]*)", text)
    text = obj._canonical(text)
    mtl, loaded = obj._read_libraries(ctx, [lib.strip() for lib in libs if lib.strip()])
    used = sorted({" ".join(n.split()) for n in re.findall(r"(?m)^usemtl ([^\n]+)$", text)})
    if used and not libs:
        shown = ", ".join(used[:4]) + (", ..." if len(used) > 4 else "")
        ctx.warn(f"faces use materials ({shown}) but the file names no material library; "
                 "default material used")
    for name in used:
        if name not in mtl and loaded:
            ctx.warn(f"material '{name}' is not defined in the material library; default used")
    if re.search(r"(?m)^[lp] ", text):
        ctx.warn("OBJ line (l) and point (p) elements are not drawn")
    careful = bool(obj._NEG_INDEX.search(text) or obj._ZERO_INDEX.search(text))
    if careful:
        text = obj._careful_text(ctx, text)
    textures: dict = {}
    saved = list(ctx.warnings)
    try:
        return _obj_items(ctx, obj._trimesh_parse(text, used), mtl, textures)
    except (IndexError, ValueError, TypeError, obj._Malformed):
        if careful:
            raise
    ctx.warnings[:] = saved
    text = obj._careful_text(ctx, text)
    return _obj_items(ctx, obj._trimesh_parse(text, used), mtl, textures)


def _obj_items(ctx, result: dict, mtl: dict, textures: dict) -> list:
    if "geometry" not in result:
        verts = result.get("vertices")
        if verts is not None and len(verts):
            ctx.warn(f"OBJ holds {len(verts)} points and no faces; skipped")
        return []
    parts = [_obj_part(ctx, name, g, mtl, textures) for name, g in result["geometry"].items()]
    items = [lm.finalize(p, ctx) for p in parts]
    return [i for i in items if i is not None]


def _obj_part(ctx, name, g: dict, mtl: dict, textures: dict):
    from pixelview.scene import obj

    verts = np.asarray(g.get("vertices"), dtype=np.float64)
    if verts.ndim != 2 or verts.shape[1] != 3:
        raise obj._Malformed(f"vertices of shape {verts.shape}")
    faces = lm.fan_triangulate(np.asarray(g.get("faces"), dtype=np.int64))
    visual = g.get("visual")
    matname = getattr(getattr(visual, "material", None), "name", None)
    uvs = getattr(visual, "uv", None)
    if uvs is not None:
        uvs = np.asarray(uvs, dtype=np.float64)
        uvs = uvs[:, :2] if uvs.ndim == 2 and uvs.shape[0] == len(verts) else None
    normals = g.get("vertex_normals")
    if normals is not None:
        normals = np.asarray(normals, dtype=np.float64)
        if normals.shape != verts.shape:
            normals = None
    colors = g.get("vertex_colors")
    if colors is not None:
        colors = lm.srgb_to_linear(np.asarray(colors), len(verts))
    mat = obj._material(ctx, matname, mtl, textures)
    if mat.texture is not None and uvs is None:
        ctx.warn(f"material '{mat.name}' has a texture but its faces have no UVs; rendered "
                 "untextured")
        mat.texture = None
    return lm.MeshPart(name=matname or name, positions=verts, faces=faces, transform=np.eye(4),
                       cull_if_closed=True, material=mat, normals=normals, uvs=uvs,
                       colors=colors)


@contextmanager
def legacy_readers():
    """``load_scene`` reads PLY / STL / OBJ with the readers above while inside."""
    from pixelview.scene import load

    saved = dict(load.READERS)
    load.READERS.update({".ply": ("legacy_readers", "read_ply"),
                         ".stl": ("legacy_readers", "read_stl"),
                         ".obj": ("legacy_readers", "read_obj")})
    try:
        yield
    finally:
        load.READERS.clear()
        load.READERS.update(saved)


def load_legacy(path, limits=None):
    """What the loader before issue 23 item 6 made of ``path``: a Scene, or the LoadError."""
    from pixelview.errors import LoadError
    from pixelview.scene.load import load_scene

    with legacy_readers():
        try:
            return load_scene(path, limits)
        except LoadError as e:
            return e
