"""glTF meshes -> draw items (identity node transform; ``build.py`` instances them).

- Primitives with the same material, attributes and morph target count are merged into one
  item. ``TRIANGLES``, ``TRIANGLE_STRIP`` and ``TRIANGLE_FAN`` are drawn; points and lines are
  skipped with a warning.
- UVs: the material's ``texCoord`` set, ``KHR_texture_transform`` applied, then flipped to the
  OpenGL convention (``v = 1 - v``: glTF's v = 0 is the top of the image).
- Colours: ``baseColorFactor`` and ``COLOR_0`` are linear, kept as float.
- Skinning: ``JOINTS_n`` / ``WEIGHTS_n`` read raw here (cleaned per skin when instanced).
- Morph targets: ``POSITION`` and ``NORMAL`` deltas (sparse accessors included; ``TANGENT`` is
  not used by the chain); a mesh whose primitives have different target counts loses its
  targets, with a warning; NaN deltas become 0, with a warning.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...mesh import MeshPart, finalize
from .accessors import decode_draco, read_accessor, read_indices
from .document import Bad, Doc, is_int
from .materials import material as read_material
from .skins import influences

#: Most morph targets one mesh may have (the weights texture is T x 1 texels).
MAX_TARGETS = 256


class Skip(Exception):
    """A primitive that is valid but not drawn (points, lines)."""



def build_mesh(doc: Doc, mi: int) -> tuple[list, np.ndarray | None]:
    """The draw items of mesh ``mi`` (identity node transform), primitives merged by material,
    and the mesh's default morph weights (None: no morph targets)."""
    ctx = doc.ctx
    mesh = doc.array("meshes")[mi]
    if not isinstance(mesh, dict):
        ctx.warn(f"mesh {mi} is not an object, skipped")
        return [], None
    mname = mesh.get("name") if isinstance(mesh.get("name"), str) else f"mesh {mi}"
    prims = mesh.get("primitives")
    if not isinstance(prims, list):
        ctx.warn(f"mesh '{mname}': 'primitives' missing, skipped")
        return [], None
    counts = {len(p["targets"]) for p in prims
              if isinstance(p, dict) and isinstance(p.get("targets"), list)}
    counts |= {0 for p in prims if isinstance(p, dict) and not isinstance(p.get("targets"), list)}
    use_targets = len(counts) == 1 and 0 < next(iter(counts)) <= MAX_TARGETS
    if len(counts) > 1:
        ctx.warn(f"mesh '{mname}': primitives have different morph target counts "
                 f"({', '.join(map(str, sorted(counts)))}); morph targets ignored")
    elif counts and next(iter(counts)) > MAX_TARGETS:
        ctx.warn(f"mesh '{mname}': {next(iter(counts))} morph targets (limit {MAX_TARGETS}); "
                 "ignored")
    groups: dict[tuple, list] = {}
    for k, p in enumerate(prims):
        what = f"mesh '{mname}' primitive {k}"
        try:
            prim = _read_primitive(doc, p, what, use_targets)
        except Skip as e:
            ctx.warn(f"{what}: {e}, skipped")
            continue
        except Bad as e:
            ctx.warn(f"{e}; primitive skipped")
            continue
        key = (prim["material_index"], prim["normals"] is not None, prim["uvs"] is not None,
               prim["colors"] is not None, prim["joints"] is not None and
               prim["joints"].shape[1], prim["morph_positions"] is not None)
        groups.setdefault(key, []).append(prim)
    items = []
    for prims_ in groups.values():
        part = _merge(prims_, mname)
        item = finalize(part, ctx)
        if item is not None:
            items.append(item)
    defaults = None
    if use_targets and any(it.morph is not None for it in items):
        t = next(iter(counts))
        defaults = np.zeros(t)
        w = mesh.get("weights")
        if w is not None:
            try:
                defaults = np.array(Doc.numbers(mesh, "weights", t, None, f"mesh '{mname}'"))
                if not np.isfinite(defaults).all():
                    raise Bad(f"mesh '{mname}': 'weights' not finite")
            except Bad as e:
                ctx.warn(f"{e}; morph weights 0 used")
                defaults = np.zeros(t)
    return items, defaults


VERTEX_KEYS = ("positions", "normals", "uvs", "colors", "joints", "weights", "morph_positions",
               "morph_normals")


def _merge(prims: list, name: str) -> MeshPart:
    first = prims[0]
    if all(p["source"] is not None and p["source"] == first["source"] for p in prims):
        faces = np.concatenate([p["faces"] for p in prims])
        v = {k: first[k] for k in VERTEX_KEYS}
    else:
        offs = np.cumsum([0] + [len(p["positions"]) for p in prims])
        faces = np.concatenate([p["faces"] + o for p, o in zip(prims, offs)])
        v = {k: None if first[k] is None or any(p[k] is None for p in prims)
             else np.concatenate([p[k] for p in prims]) for k in VERTEX_KEYS}
    return MeshPart(name=name, positions=v["positions"], faces=faces, transform=np.eye(4),
                    material=first["material"], normals=v["normals"], uvs=v["uvs"],
                    colors=v["colors"], skin_joints=v["joints"], skin_weights=v["weights"],
                    morph_positions=v["morph_positions"], morph_normals=v["morph_normals"])


def _read_primitive(doc: Doc, p, what: str, use_targets: bool) -> dict:
    ctx = doc.ctx
    if not isinstance(p, dict):
        raise Bad(f"{what} is not an object")
    attrs = p.get("attributes")
    if not isinstance(attrs, dict):
        raise Bad(f"{what}: 'attributes' missing")
    mode = Doc.int_field(p, "mode", what, default=4, hi=6)
    if mode < 4:
        raise Skip(("points", "lines", "line loop", "line strip")[mode] + " are not drawn")
    if "POSITION" not in attrs:
        raise Bad(f"{what}: no POSITION attribute")
    draco = Doc.obj_field(p, "extensions").get("KHR_draco_mesh_compression")
    decoded = {}
    if draco is not None:
        if mode != 4:
            raise Bad(f"{what}: Draco primitive with mode {mode} (only triangles allowed)")
        faces, decoded = decode_draco(doc, draco, attrs, what)

    def attribute(sem, types):
        if sem in decoded:
            return decoded[sem]
        return read_accessor(doc, attrs[sem], f"{what} {sem}", types=types)

    pos = attribute("POSITION", ("VEC3",))
    if pos.shape[1] != 3:
        raise Bad(f"{what}: POSITION is not 3-component")
    n = pos.shape[0]
    if draco is None:
        if "indices" in p:
            idx = read_indices(doc, p["indices"], f"{what} indices")
        else:
            idx = np.arange(n, dtype=np.int64)
        faces = _triangles(idx, mode, what, ctx)

    mi = p.get("material")
    mat, texcoord, xform = read_material(doc, mi)

    def optional(sem, types, width):
        if sem not in attrs and sem not in decoded:
            return None
        try:
            a = attribute(sem, types)
        except Bad as e:
            ctx.warn(f"{e}; {sem} ignored")
            return None
        if a.shape[0] != n or a.shape[1] < width:
            ctx.warn(f"{what}: {sem} has {a.shape[0]} elements for {n} vertices; ignored")
            return None
        return a

    normals = optional("NORMAL", ("VEC3",), 3)
    uv_sem = f"TEXCOORD_{texcoord}"
    uvs = optional(uv_sem, ("VEC2",), 2)
    if uvs is not None:
        uvs = uvs[:, :2]
        if xform is not None:
            uvs = uvs @ xform[:2, :2].T + xform[:2, 2]
        uvs = np.column_stack([uvs[:, 0], 1.0 - uvs[:, 1]])  # glTF v down -> OpenGL v up
    if mat.texture is not None and uvs is None:
        ctx.warn(f"{what}: material '{mat.name}' has a texture but the primitive has no "
                 f"{uv_sem}; rendered untextured")
        mat = dataclasses.replace(mat, texture=None)
    colors = optional("COLOR_0", ("VEC3", "VEC4"), 3)
    if colors is not None and colors.shape[1] == 3:
        colors = np.column_stack([colors, np.ones(n)])
    joints = weights = None
    if "JOINTS_0" in attrs and draco is None:
        try:
            jw = influences(doc, attrs, n, what)
        except Bad as e:
            ctx.warn(f"{e}; the primitive is not skinned")
            jw = None
        if jw is not None:
            joints, weights = jw
    mpos, mnrm = (_targets(doc, p["targets"], n, normals is not None, what)
                  if use_targets and draco is None else (None, None))
    source = None
    if draco is None:
        source = (attrs.get("POSITION"), attrs.get("NORMAL"), attrs.get(uv_sem),
                  attrs.get("COLOR_0"), mi, tuple(sorted((k, repr(v)) for k, v in attrs.items()
                                                         if k[:6] in ("JOINTS", "WEIGHT"))),
                  repr(p.get("targets")))
    return {"positions": pos, "faces": faces, "normals": normals, "uvs": uvs, "colors": colors,
            "material": mat, "material_index": mi if is_int(mi) else None, "source": source,
            "joints": joints, "weights": weights, "morph_positions": mpos,
            "morph_normals": mnrm}


def _targets(doc: Doc, targets: list, n: int, has_normals: bool, what: str):
    """``(position deltas n x T x 3, normal deltas n x T x 3 or None)`` of a primitive."""
    ctx = doc.ctx
    pos = np.zeros((n, len(targets), 3))
    nrm = np.zeros((n, len(targets), 3)) if has_normals else None
    any_normal = False
    for t, tg in enumerate(targets):
        tw = f"{what} morph target {t}"
        if not isinstance(tg, dict):
            ctx.warn(f"{tw} is not an object; zero deltas used")
            continue
        if "POSITION" not in tg and "NORMAL" not in tg:      # {} (issue 23): legal, moves nothing
            ctx.warn(f"{tw} is empty (no POSITION or NORMAL deltas): it moves nothing")
        for sem, out in (("POSITION", pos), ("NORMAL", nrm)):
            if sem not in tg or out is None:
                continue
            try:
                d = read_accessor(doc, tg[sem], f"{tw} {sem}", types=("VEC3",))
                if len(d) != n:
                    raise Bad(f"{tw} {sem}: {len(d)} deltas for {n} vertices")
            except Bad as e:
                ctx.warn(f"{e}; zero deltas used")
                continue
            if not np.isfinite(d).all():
                ctx.warn(f"{tw} {sem}: NaN/Inf deltas set to 0")
                d = np.where(np.isfinite(d), d, 0.0)
            out[:, t] = d
            any_normal |= sem == "NORMAL"
    return pos, (nrm if any_normal else None)


def _triangles(idx: np.ndarray, mode: int, what: str, ctx) -> np.ndarray:
    k = idx.size
    if mode == 4:
        if k % 3:
            ctx.warn(f"{what}: {k} indices is not a multiple of 3; last {k % 3} ignored")
        return idx[: k - k % 3].reshape(-1, 3)
    if k < 3:
        return np.zeros((0, 3), dtype=np.int64)
    if mode == 5:  # strip: odd triangles swap their first two corners to keep the winding
        odd = (np.arange(k - 2) % 2).astype(bool)
        a, b, c = idx[:-2], idx[1:-1], idx[2:]
        tri = np.stack([np.where(odd, b, a), np.where(odd, a, b), c], axis=1)
    else:          # fan
        tri = np.stack([idx[1:-1], idx[2:], np.full(k - 2, idx[0])], axis=1)
    # strips join their runs with deliberately degenerate triangles: dropped silently
    ok = (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) & (tri[:, 0] != tri[:, 2])
    return tri[ok]


