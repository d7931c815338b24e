"""glTF nodes, meshes, materials and textures -> draw items.

- The default scene (``scene``, else scene 0, else every root node) is walked; world transforms
  are composed in float64 (``matrix`` or TRS). A node reached twice (a cycle or a shared child,
  both invalid glTF) is visited once, with a warning. A node whose world transform is singular
  (a zero scale) or not finite is skipped with a warning; a negative scale is kept
  (``DrawItem.mirrored``).
- Each mesh is built once and its arrays are shared by all nodes that instance it. Primitives
  with the same material and attributes are merged into one item.
- ``TRIANGLES``, ``TRIANGLE_STRIP`` and ``TRIANGLE_FAN`` are drawn; points and lines are skipped
  with a warning.
- UVs: the material's ``texCoord`` set, ``KHR_texture_transform`` applied, then flipped to the
  OpenGL convention (``v = 1 - v``: glTF's v = 0 is the top of the image).
- Colours: ``baseColorFactor`` and ``COLOR_0`` are linear, kept as float.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .gltf import Bad, Doc, hkey, is_int
from .gltf_accessors import buffer_view, decode_draco, read_accessor, read_indices
from .images import decode_texture
from .mesh import MeshPart, finalize
from .animation import trs_matrix
from .model import Animation, AnimationChannel, Material, Node
from .resolve import ResolveError, decode_data_uri, is_data_uri

#: Most draw items one file may produce (instancing can multiply them).
MAX_ITEMS = 20000
ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")


class Skip(Exception):
    """A primitive that is valid but not drawn (points, lines)."""


def build_parts(doc: Doc) -> list:
    ctx = doc.ctx
    instances = _instances(doc)
    items = []
    meshes: dict[int, list] = {}
    for ni, name, mi, world in instances:
        if mi not in meshes:
            meshes[mi] = _build_mesh(doc, mi)
        if not meshes[mi]:
            continue
        problem = _transform_problem(world)
        if problem:
            ctx.warn(f"node '{name}': {problem}, skipped")
            continue
        for item in meshes[mi]:
            if len(items) >= MAX_ITEMS:
                ctx.warn(f"more than {MAX_ITEMS} draw items; the rest are not drawn")
                return items
            label = name if len(meshes[mi]) == 1 else f"{name}/{item.material.name}"
            items.append(dataclasses.replace(item, name=label, node=ni, offset=item.transform,
                                             transform=world @ item.transform))
    ctx.animations = read_animations(doc) if items else []
    return items


# -- nodes ----------------------------------------------------------------------------------

def _instances(doc: Doc) -> list:
    """(node index, name, mesh index, world matrix) for every node with a mesh."""
    ctx, tree = doc.ctx, doc.tree
    nodes = doc.array("nodes")
    scenes = doc.array("scenes")
    roots = None
    if scenes:
        si = tree.get("scene", 0)
        try:
            sc = doc.item("scenes", si, "scene")
            roots = sc.get("nodes", [])
            if not isinstance(roots, list):
                raise Bad(f"scene {si}: 'nodes' is not an array")
        except Bad as e:
            ctx.warn(f"{e}; drawing all root nodes")
            roots = None
    if roots is None:
        children = set()
        for n in nodes:
            if isinstance(n, dict) and isinstance(n.get("children"), list):
                children.update(int(c) for c in n["children"] if is_int(c))
        roots = [i for i in range(len(nodes)) if i not in children]
        if not nodes and doc.array("meshes"):
            return [(None, f"mesh {i}", i, np.eye(4)) for i in range(len(doc.array("meshes")))]
    out, seen = [], set()
    ctx.nodes, ctx.node_order = {}, []        # kept for re-posing (scene/animation.py)
    stack = [(r, np.eye(4), None) for r in reversed(roots)]
    while stack:
        ni, parent, parent_index = stack.pop()
        try:
            node = doc.item("nodes", ni, "node")
            ni = int(ni)
            if ni in seen:
                ctx.warn(f"node {ni} is reached twice (a cycle or a shared child); drawn once")
                continue
            seen.add(ni)
            local, rec = _node_matrix(node, f"node {ni}", parent_index)
        except Bad as e:
            ctx.warn(f"{e}; node skipped")
            continue
        ctx.nodes[ni] = rec
        ctx.node_order.append(ni)
        world = parent @ local
        name = node.get("name") if isinstance(node.get("name"), str) else f"node {ni}"
        if "mesh" in node:
            mi = node["mesh"]
            if is_int(mi) and 0 <= int(mi) < len(doc.array("meshes")):
                out.append((ni, name, int(mi), world))
            else:
                ctx.warn(f"node '{name}': mesh {mi!r} out of range, skipped")
        kids = node.get("children", [])
        if not isinstance(kids, list):
            ctx.warn(f"node '{name}': 'children' is not an array")
            continue
        stack.extend((c, world, ni) for c in reversed(kids))
    return out


def _node_matrix(node: dict, what: str, parent: int | None = None) -> tuple:
    """The node's local matrix and its record for re-posing (``Node``)."""
    if node.get("matrix") is not None:
        m = np.array(Doc.numbers(node, "matrix", 16, None, what), dtype=np.float64)
        m = m.reshape(4, 4).T  # column-major
        return m, Node(parent=parent, matrix=m)
    t = np.array(Doc.numbers(node, "translation", 3, (0, 0, 0), what), np.float64)
    q = np.array(Doc.numbers(node, "rotation", 4, (0, 0, 0, 1), what), np.float64)
    s = np.array(Doc.numbers(node, "scale", 3, (1, 1, 1), what), np.float64)
    ln = np.linalg.norm(q)
    if not np.isfinite(ln) or ln == 0:
        raise Bad(f"{what}: rotation quaternion has zero or non-finite length")
    q = q / ln
    return trs_matrix(t, q, s), Node(parent=parent, translation=t, rotation=q, scale=s)


# -- animations -----------------------------------------------------------------------------

ANIMATED_PATHS = {"translation": 3, "rotation": 4, "scale": 3}
MAX_ANIMATIONS = 64


def read_animations(doc: Doc) -> list:
    """The node animations (translation / rotation / scale) of the file; a broken channel is
    skipped with a warning, morph-target weights are not supported (warned once)."""
    ctx = doc.ctx
    out = []
    anims = doc.array("animations")
    weights_warned = False
    for ai, a in enumerate(anims[:MAX_ANIMATIONS]):
        what = f"animation {ai}"
        if not isinstance(a, dict):
            ctx.warn(f"{what}: not an object, skipped")
            continue
        name = a.get("name") if isinstance(a.get("name"), str) else what
        samplers = a.get("samplers") if isinstance(a.get("samplers"), list) else []
        channels = []
        for ci, ch in enumerate(a.get("channels") if isinstance(a.get("channels"), list)
                                else []):
            cw = f"{what} channel {ci}"
            try:
                if not isinstance(ch, dict) or not isinstance(ch.get("target"), dict):
                    raise Bad(f"{cw}: no target")
                path = ch["target"].get("path")
                if path == "weights":
                    if not weights_warned:
                        ctx.warn(f"'{name}': morph-target weight animation is not supported")
                        weights_warned = True
                    continue
                if path not in ANIMATED_PATHS:
                    raise Bad(f"{cw}: unknown path {path!r}")
                ni = ch["target"].get("node")
                if not is_int(ni) or int(ni) not in ctx.nodes:
                    raise Bad(f"{cw}: node {ni!r} is not in the scene")
                node = ctx.nodes[int(ni)]
                if node.matrix is not None:
                    raise Bad(f"{cw}: node {ni} has a matrix (glTF animates only TRS nodes)")
                si = ch.get("sampler")
                if not is_int(si) or not 0 <= int(si) < len(samplers) or \
                        not isinstance(samplers[int(si)], dict):
                    raise Bad(f"{cw}: sampler {si!r} out of range")
                channels.append(_channel(doc, samplers[int(si)], int(ni), path, cw))
            except Bad as e:
                ctx.warn(f"{e}; channel skipped")
        if channels:
            duration = max(float(c.times[-1]) for c in channels)
            out.append(Animation(name=name, channels=channels, duration=duration))
    if len(anims) > MAX_ANIMATIONS:
        ctx.warn(f"{len(anims)} animations: only the first {MAX_ANIMATIONS} are read")
    return out


def _channel(doc: Doc, sampler: dict, node: int, path: str, what: str) -> AnimationChannel:
    interp = sampler.get("interpolation", "LINEAR")
    if interp not in ("LINEAR", "STEP", "CUBICSPLINE"):
        raise Bad(f"{what}: unknown interpolation {interp!r}")
    times = read_accessor(doc, sampler.get("input"), f"{what} input", types=("SCALAR",))
    times = times.reshape(-1)
    k = ANIMATED_PATHS[path]
    vals = read_accessor(doc, sampler.get("output"), f"{what} output",
                         types=("VEC4",) if k == 4 else ("VEC3",))
    n = len(times)
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
        raise Bad(f"{what}: key times not finite and ascending")
    if not np.all(np.isfinite(vals)):
        raise Bad(f"{what}: NaN/Inf key values")
    if interp == "CUBICSPLINE":
        if len(vals) != 3 * n:
            raise Bad(f"{what}: {len(vals)} CUBICSPLINE values for {n} keys (need {3 * n})")
        vals = vals.reshape(n, 3, k)
    elif len(vals) != n:
        raise Bad(f"{what}: {len(vals)} values for {n} keys")
    if path == "rotation":
        ln = np.linalg.norm(vals if interp != "CUBICSPLINE" else vals[:, 1], axis=-1)
        if np.any(ln == 0):
            raise Bad(f"{what}: zero-length rotation keys")
    return AnimationChannel(node=node, path=path, times=times.astype(np.float64),
                            values=vals.astype(np.float64), interpolation=interp)


def _transform_problem(t: np.ndarray) -> str | None:
    if not np.isfinite(t).all():
        return "non-finite transform"
    if np.abs(t[3] - [0, 0, 0, 1]).max() > 1e-9:
        return "projective transform (last row not 0 0 0 1)"
    sv = np.linalg.svd(t[:3, :3], compute_uv=False)
    if not sv[0] > 0 or sv[-1] <= 1e-12 * sv[0]:
        return "zero scale (singular transform)"
    return None


# -- meshes -----------------------------------------------------------------------------------

def _build_mesh(doc: Doc, mi: int) -> list:
    """The draw items of mesh ``mi`` (identity node transform), primitives merged by material."""
    ctx = doc.ctx
    mesh = doc.array("meshes")[mi]
    if not isinstance(mesh, dict):
        ctx.warn(f"mesh {mi} is not an object, skipped")
        return []
    mname = mesh.get("name") if isinstance(mesh.get("name"), str) else f"mesh {mi}"
    prims = mesh.get("primitives")
    if not isinstance(prims, list):
        ctx.warn(f"mesh '{mname}': 'primitives' missing, skipped")
        return []
    groups: dict[tuple, list] = {}
    for k, p in enumerate(prims):
        what = f"mesh '{mname}' primitive {k}"
        try:
            prim = _read_primitive(doc, p, what)
        except Skip as e:
            ctx.warn(f"{what}: {e}, skipped")
            continue
        except Bad as e:
            ctx.warn(f"{e}; primitive skipped")
            continue
        key = (prim["material_index"], prim["normals"] is not None, prim["uvs"] is not None,
               prim["colors"] is not None)
        groups.setdefault(key, []).append(prim)
    items = []
    for prims_ in groups.values():
        part = _merge(prims_, mname)
        item = finalize(part, ctx)
        if item is not None:
            items.append(item)
    return items


def _merge(prims: list, name: str) -> MeshPart:
    first = prims[0]
    if all(p["source"] is not None and p["source"] == first["source"] for p in prims):
        faces = np.concatenate([p["faces"] for p in prims])
        pos, nrm, uvs, col = first["positions"], first["normals"], first["uvs"], first["colors"]
    else:
        offs = np.cumsum([0] + [len(p["positions"]) for p in prims])
        faces = np.concatenate([p["faces"] + o for p, o in zip(prims, offs)])
        cat = (lambda k: None if first[k] is None else np.concatenate([p[k] for p in prims]))
        pos, nrm, uvs, col = cat("positions"), cat("normals"), cat("uvs"), cat("colors")
    return MeshPart(name=name, positions=pos, faces=faces, transform=np.eye(4),
                    material=first["material"], normals=nrm, uvs=uvs, colors=col)


def _read_primitive(doc: Doc, p, what: str) -> dict:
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
    mat, texcoord, xform = _material(doc, mi)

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
    source = None
    if draco is None:
        source = (attrs.get("POSITION"), attrs.get("NORMAL"), attrs.get(uv_sem),
                  attrs.get("COLOR_0"), mi)
    return {"positions": pos, "faces": faces, "normals": normals, "uvs": uvs, "colors": colors,
            "material": mat, "material_index": mi if is_int(mi) else None, "source": source}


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


# -- materials and textures ------------------------------------------------------------------

def _material(doc: Doc, mi):
    """(Material, texCoord set, 3x3 UV transform or None) of material ``mi``, cached."""
    key = ("mat", None if mi is None else hkey(mi))
    if key in doc.cache:
        return doc.cache[key]
    ctx = doc.ctx
    if mi is None:
        res = (Material(name="default", base_color=(1.0, 1.0, 1.0, 1.0), double_sided=False),
               0, None)
        doc.cache[key] = res
        return res
    try:
        m = doc.item("materials", mi, "material")
    except Bad as e:
        ctx.warn(f"{e}; default material used")
        res = (Material(name="default", double_sided=False), 0, None)
        doc.cache[key] = res
        return res
    name = m.get("name") if isinstance(m.get("name"), str) else f"material {int(mi)}"
    what = f"material '{name}'"
    pbr = Doc.obj_field(m, "pbrMetallicRoughness")
    exts = Doc.obj_field(m, "extensions")
    sg = exts.get("KHR_materials_pbrSpecularGlossiness")
    factor_key, tex_key, src = "baseColorFactor", "baseColorTexture", pbr
    if not pbr and isinstance(sg, dict):
        factor_key, tex_key, src = "diffuseFactor", "diffuseTexture", sg
    try:
        factor = Doc.numbers(src, factor_key, 4, (1, 1, 1, 1), what)
    except Bad as e:
        ctx.warn(f"{e}; white used")
        factor = [1.0, 1.0, 1.0, 1.0]
    factor = tuple(float(np.clip(np.nan_to_num(f, nan=1.0), 0.0, 1.0)) for f in factor)
    alpha_mode = m.get("alphaMode", "OPAQUE")
    if alpha_mode not in ALPHA_MODES:
        ctx.warn(f"{what}: unknown alphaMode {alpha_mode!r}; OPAQUE used")
        alpha_mode = "OPAQUE"
    cutoff = m.get("alphaCutoff", 0.5)
    if not isinstance(cutoff, (int, float)) or isinstance(cutoff, bool) or not (
            0.0 <= cutoff < float("inf")):
        ctx.warn(f"{what}: bad alphaCutoff {cutoff!r}; 0.5 used")
        cutoff = 0.5
    texture, texcoord, xform = None, 0, None
    info = src.get(tex_key)
    if isinstance(info, dict):
        try:
            texcoord = Doc.int_field(info, "texCoord", what, default=0, hi=31)
            tt = Doc.obj_field(info, "extensions").get("KHR_texture_transform")
            if isinstance(tt, dict):
                xform = _uv_transform(tt, what)
                texcoord = Doc.int_field(tt, "texCoord", what, default=texcoord, hi=31)
            texture = _texture(doc, info.get("index"), what)
        except Bad as e:
            ctx.warn(f"{e}; rendered untextured")
            texture = None
    mat = Material(name=name, base_color=factor, texture=texture,
                   double_sided=m.get("doubleSided") is True, alpha_mode=alpha_mode,
                   alpha_cutoff=float(cutoff))
    doc.cache[key] = (mat, texcoord, xform)
    return doc.cache[key]


def _uv_transform(tt: dict, what: str) -> np.ndarray:
    ox, oy = Doc.numbers(tt, "offset", 2, (0, 0), what)
    sx, sy = Doc.numbers(tt, "scale", 2, (1, 1), what)
    r = tt.get("rotation", 0.0)
    if not isinstance(r, (int, float)) or isinstance(r, bool):
        raise Bad(f"{what}: KHR_texture_transform rotation is not a number")
    c, s = np.cos(r), np.sin(r)
    t = np.array([[1, 0, ox], [0, 1, oy], [0, 0, 1]], dtype=np.float64)
    rot = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]], dtype=np.float64)
    sc = np.diag([sx, sy, 1.0])
    m = t @ rot @ sc
    if not np.isfinite(m).all():
        raise Bad(f"{what}: KHR_texture_transform is not finite")
    return m


def _texture(doc: Doc, ti, what: str):
    tex = doc.item("textures", ti, f"{what} texture")
    source = tex.get("source")
    exts = Doc.obj_field(tex, "extensions")
    if source is None:
        webp = exts.get("EXT_texture_webp")
        if isinstance(webp, dict) and "source" in webp:
            source = webp["source"]
        elif "KHR_texture_basisu" in exts:
            doc.ctx.warn(f"{what}: KTX2/Basis Universal textures are not supported; "
                         "rendered untextured")
            return None
        else:
            raise Bad(f"{what}: texture {ti} has no image source")
    key = ("img", hkey(source))
    if key not in doc.cache:
        doc.cache[key] = _image(doc, source, what)
    return doc.cache[key]


def _image(doc: Doc, source, what: str):
    ctx = doc.ctx
    img = doc.item("images", source, f"{what} image")
    si = int(source)
    uri = img.get("uri")
    mime = img.get("mimeType", "")
    label = f"{what}: image {si}"
    if isinstance(uri, str):
        if is_data_uri(uri):
            try:
                data = decode_data_uri(uri)
            except ResolveError as e:
                ctx.warn(f"{label}: {e}; rendered untextured")
                return None
        else:
            label = f"{what}: image {si} '{uri if len(uri) <= 60 else uri[:57] + '...'}'"
            try:
                data = ctx.resolver.read(uri, uri=True)
            except ResolveError as e:
                ctx.warn(f"{what}: image {si} {e.describe(uri)}; rendered untextured")
                return None
    elif "bufferView" in img:
        buf, start, length, _ = buffer_view(doc, img["bufferView"], label)
        data = bytes(buf[start:start + length])
    else:
        raise Bad(f"{label} has neither uri nor bufferView")
    if mime == "image/ktx2" or data[:12] == b"\xabKTX 20\xbb\r\n\x1a\n":
        ctx.warn(f"{label}: KTX2 textures are not supported; rendered untextured")
        return None
    return decode_texture(data, label, ctx)
