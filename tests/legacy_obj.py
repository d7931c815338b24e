"""The OBJ reader before the memory-lean loader (issue 14), frozen (pixelview/scene/obj.py at
8788cb0, the plain-file block parser not yet there; finalize is the frozen one of
tests/legacy_mesh.py): the oracle that tests/test_loader_memory.py runs live beside the current
reader. Not imported by pixelview. The original docstring follows.

Wavefront OBJ (+ MTL) via ``trimesh.exchange.obj.load_obj``, after a clean-up of the text.

trimesh's OBJ parser is fast but brittle, so the text it sees is first made regular here:

- decoded from any encoding (BOM, UTF-8, UTF-16 without BOM, charset-normalizer guess);
- line continuations joined, tabs and repeated blanks collapsed, indentation and comments removed;
- vertex tokens that are not numbers (``1.#IND``, ``-1.#INF``, ``garbage``) read as NaN/Inf (the
  faces touching them are then dropped by :func:`~pixelview.scene.mesh.finalize`);
- when a face uses negative (relative) or zero indices, or trimesh fails on the text, every
  line is regularised (:func:`_careful_text`): vertex lines get a fixed number of numbers, face
  lines absolute indices (faces with an invalid index dropped, counted), unknown statements are
  dropped; then trimesh parses it again;
- ``mtllib`` lines are replaced by one synthetic library that names every ``usemtl`` material,
  so trimesh splits the faces by material and reports each part's material name, but never
  reads a file. The real ``.mtl`` files and their textures are read here, through the
  folder-restricted resolver, with texture sizes checked before decoding.

Materials: ``Kd`` x ``d`` is the linear base colour (``Tr`` is read as ``1 - d``, except that
``Tr 1`` means opaque: MeshLab writes it for opaque materials); ``map_Kd`` the texture (its
options such as ``-s 1 1 1`` are skipped). OBJ UVs already use v = 0 at the image bottom. Vertex
colours (``v x y z r g b``) are taken as sRGB and decoded to linear. Faces are split by material;
quads and n-gons are triangulated as fans. OBJ has no face culling information: double-sided.
"""

from __future__ import annotations

import io
import re

import numpy as np

from pixelview.scene.readers.images import decode_texture
from legacy_mesh import MeshPart, fan_triangulate, finalize, srgb_to_linear
from pixelview.scene.model import Material
from pixelview.scene.readers.resolve import ResolveError
from pixelview.scene.readers.text import decode_text

_MTL_NAME = "__pixelview__.mtl"
_NOT_NUMBER_LINE = re.compile(r"(?m)^(v[tn]?) ([^\n]*[^0-9eE.+\- \n][^\n]*)$")
_MSVC_ANY = re.compile(r"(?i)#(?:IND|INF|QNAN|SNAN|NAN)")
# one quantifier over the digits and dots before '#' (never two optional runs in a row such as
# \d*\.?\d*: on a failed match those split a digit run in every way, quadratic in its length);
# the look-behind keeps a match from starting inside a token, so the scan is linear
_MSVC_INF = re.compile(r"(?i)(?<![\w.#+-])([-+]?)[\d.]*#INF\w*")
_MSVC_NAN = re.compile(r"(?i)(?<![\w.#+-])[-+]?[\d.]*#(?:IND|QNAN|SNAN|NAN)\w*")
# a face line holding a '-' (negative, i.e. relative, index) or an index that is 0
_NEG_INDEX = re.compile(r"(?m)^f [^-\n]*-")
_ZERO_INDEX = re.compile(r"(?m)^f [^\n]*?(?<![0-9])0+(?![0-9.])")
# map_Kd options and their argument counts (MTL spec)
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1, "-type": 1}


def read_obj(ctx, data: bytes) -> list:
    text = decode_text(data).replace("\\\n", " ")
    libs = re.findall(r"(?m)^[ \t]*mtllib[ \t]+([^\n#]*)", text)
    text = _canonical(text)
    mtl, loaded = _read_libraries(ctx, [lib.strip() for lib in libs if lib.strip()])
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
    careful = bool(_NEG_INDEX.search(text) or _ZERO_INDEX.search(text))
    if careful:
        text = _careful_text(ctx, text)
    textures: dict = {}
    saved = list(ctx.warnings)
    try:
        return _items(ctx, _trimesh_parse(text, used), mtl, textures)
    except (IndexError, ValueError, TypeError, _Malformed):
        if careful:
            raise
    # trimesh failed on the fast path (inconsistent vertex lines, bad indices): regularise
    # every line and parse again
    ctx.warnings[:] = saved
    text = _careful_text(ctx, text)
    return _items(ctx, _trimesh_parse(text, used), mtl, textures)


class _Malformed(Exception):
    """trimesh returned arrays of a shape that cannot be right."""


def _items(ctx, result: dict, mtl: dict, textures: dict) -> list:
    if "geometry" not in result:
        verts = result.get("vertices")
        if verts is not None and len(verts):
            ctx.warn(f"OBJ holds {len(verts)} points and no faces; skipped")
        return []
    parts = [_part(ctx, name, g, mtl, textures) for name, g in result["geometry"].items()]
    items = [finalize(p, ctx) for p in parts]
    return [i for i in items if i is not None]


def _canonical(text: str) -> str:
    """Each substitution runs only when its trigger is present (large files stay fast)."""
    if "\t" in text or "\f" in text or "\v" in text:
        text = re.sub(r"[\t\f\v]", " ", text)
    if "#" in text:
        # MSVC's printf spellings of NaN/Inf (1.#IND, -1.#INF, 1.#QNAN) before '#' starts
        # comments
        if _MSVC_ANY.search(text):
            text = _MSVC_INF.sub(lambda m: f"{m.group(1)}inf", text)
            text = _MSVC_NAN.sub("nan", text)
        text = re.sub(r"#[^\n]*", "", text)
    if "  " in text:
        text = re.sub(r" {2,}", " ", text)
    if "\n " in text or text.startswith(" "):
        text = re.sub(r"(?m)^ ", "", text)
    if " \n" in text or text.endswith(" "):
        text = re.sub(r" +(?=\n|$)", "", text)
    if "mtllib" in text:
        text = re.sub(r"(?m)^mtllib\b[^\n]*\n?", "", text)
    return _NOT_NUMBER_LINE.sub(_fix_number_line, text)


def _fix_number_line(m) -> str:
    out = []
    for tok in m.group(2).split():
        try:
            float(tok)
            out.append(tok)
        except ValueError:
            low = tok.lower()
            if "inf" in low:
                out.append("-inf" if low.startswith("-") else "inf")
            else:
                out.append("nan")
    return f"{m.group(1)} {' '.join(out)}"


def _careful_text(ctx, text: str) -> str:
    """The slow, line-by-line regularisation: ``v``/``vt``/``vn`` lines get exactly 3/2/3
    numbers (6 for ``v`` when every vertex carries a colour; missing numbers become NaN, so the
    faces touching them are dropped later); face lines get absolute 1-based indices, and faces
    with an invalid vertex index are dropped (counted)."""
    lines = text.split("\n")
    vlens = [len(ln.split()) - 1 for ln in lines if ln.startswith("v ")]
    vwidth = 6 if vlens and min(vlens) >= 6 else 3
    width = {"v": vwidth, "vt": 2, "vn": 3}
    pad = {"v": "nan", "vt": "0", "vn": "nan"}
    counts = {"v": 0, "vt": 0, "vn": 0}
    out, dropped = [], 0
    for line in lines:
        key = line.split(" ", 1)[0]
        if key in counts:
            counts[key] += 1
            toks = [t if _is_float(t) else pad[key] for t in line.split()[1:width[key] + 1]]
            toks += [pad[key]] * (width[key] - len(toks))
            line = key + " " + " ".join(toks)
        elif key == "f":
            fixed = _face_line(line, counts["v"], counts["vt"], counts["vn"])
            if fixed is None:
                dropped += 1
                continue
            line = fixed
        elif key not in _KEPT:
            continue  # unknown statements (trimesh would take any line starting "f" as a face)
        out.append(line)
    if dropped:
        ctx.warn(f"dropped {dropped} faces with vertex indices out of range or malformed")
    return "\n".join(out)


_KEPT = frozenset({"usemtl", "o", "g", "s"})


def _is_float(tok: str) -> bool:
    try:
        float(tok)
        return True
    except ValueError:
        return False


def _face_line(line: str, nv: int, nvt: int, nvn: int) -> str | None:
    toks = line.split()[1:]
    if len(toks) < 3:
        return None
    res = []
    for tok in toks:
        parts = tok.split("/")
        if len(parts) > 3:
            return None
        q = []
        for slot, (p, n) in enumerate(zip(parts, (nv, nvt, nvn))):
            if p == "" and slot > 0:
                q.append("")
                continue
            try:
                i = int(p)
            except ValueError:
                return None
            if i < 0:
                i += n + 1
            if not 0 < i <= n:
                if slot == 0:
                    return None
                q.append("")  # a bad UV/normal index: the corner loses that attribute
                continue
            q.append(str(i))
        while q and q[-1] == "":
            q.pop()
        res.append("/".join(q))
    return "f " + " ".join(res)


def _trimesh_parse(text: str, used: list) -> dict:
    from trimesh.exchange.obj import load_obj

    synthetic = "".join(f"newmtl {n}\nKd 1 1 1\n" for n in used)
    body = (f"mtllib {_MTL_NAME}\n" if used else "") + text
    return load_obj(io.BytesIO(body.encode("utf-8")), resolver=_OneFile(synthetic),
                    group_material=True, skip_materials=False)


def _one_file_resolver():
    import trimesh.resolvers

    class OneFile(trimesh.resolvers.Resolver):
        """Serves the synthetic material library and nothing else: trimesh reads no file."""

        def __init__(self, mtl_text: str):
            self.mtl = mtl_text.encode("utf-8")

        def get(self, name):
            if name == _MTL_NAME:
                return self.mtl
            raise FileNotFoundError(name)

        def write(self, name, data):
            raise PermissionError("read-only")

        def namespaced(self, namespace):
            return self

        def keys(self):
            return [_MTL_NAME]

    return OneFile


def _OneFile(text):  # noqa: N802 - a factory that keeps trimesh's import lazy
    return _one_file_resolver()(text)


# -- MTL --------------------------------------------------------------------------------------

def _read_libraries(ctx, libs: list) -> dict:
    """({material name: {kd, d, tr, map_kd}}, number of libraries read) from every mtllib (the
    first definition of a name wins)."""
    out: dict = {}
    loaded = 0
    for lib in libs:
        names = [lib]
        try:
            ctx.resolver.check(lib)
        except ResolveError as e:
            if not e.refused and " " in lib:
                names = lib.split()  # "mtllib a.mtl b.mtl"
        for name in names:
            try:
                raw = ctx.resolver.read(name, max_bytes=64 << 20)
            except ResolveError as e:
                ctx.warn(f"material library {e.describe(name)}; default material used")
                continue
            loaded += 1
            for k, v in _parse_mtl(decode_text(raw)).items():
                out.setdefault(k, v)
    return out, loaded


def _parse_mtl(text: str) -> dict:
    mats, cur = {}, None
    for line in text.split("\n"):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        key, _, rest = line.replace("\t", " ").partition(" ")
        key, rest = key.lower(), " ".join(rest.split())
        if key == "newmtl":
            cur = {"name": " ".join(rest.split())}
            mats.setdefault(cur["name"], cur)
        elif cur is None:
            continue
        elif key == "kd":
            vals = _floats(rest)
            if len(vals) >= 3:
                cur["kd"] = vals[:3]
            elif len(vals) == 1:
                cur["kd"] = vals * 3
        elif key == "d":
            vals = _floats(rest.split()[-1] if rest else "")
            if vals:
                cur["d"] = vals[0]
        elif key == "tr":
            vals = _floats(rest)
            if vals:
                cur["tr"] = vals[0]
        elif key == "map_kd":
            name = _map_file(rest)
            if name:
                cur["map_kd"] = name
    return mats


def _floats(s: str) -> list:
    out = []
    for tok in s.split():
        try:
            out.append(float(tok))
        except ValueError:
            break
    return out


def _map_file(rest: str) -> str:
    toks = rest.split(" ")
    i = 0
    while i < len(toks) and toks[i].lower() in _MAP_OPTIONS:
        i += 1 + _MAP_OPTIONS[toks[i].lower()]
    return " ".join(toks[i:]).strip()


def _material(ctx, name, mtl: dict, textures: dict) -> Material:
    info = mtl.get(name) if name is not None else None
    if info is None:
        return Material(name=name or "default")
    kd = [float(np.clip(np.nan_to_num(c, nan=0.8), 0, 1)) for c in info.get("kd", [0.8] * 3)]
    if "d" in info:
        alpha = info["d"]
    elif "tr" in info:
        alpha = 1.0 if info["tr"] >= 1.0 else 1.0 - info["tr"]
    else:
        alpha = 1.0
    alpha = float(np.clip(np.nan_to_num(alpha, nan=1.0), 0, 1))
    texture = None
    if "map_kd" in info:
        tname = info["map_kd"]
        if tname not in textures:
            try:
                raw = ctx.resolver.read(tname)
                textures[tname] = decode_texture(
                    raw, f"material '{name}': texture '{tname}'", ctx)
            except ResolveError as e:
                ctx.warn(f"material '{name}': texture {e.describe(tname)}; rendered "
                         "untextured")
                textures[tname] = None
        texture = textures[tname]
    return Material(name=name, base_color=(kd[0], kd[1], kd[2], alpha), texture=texture,
                    double_sided=True, alpha_mode="BLEND" if alpha < 1.0 else "OPAQUE")


def _part(ctx, name, g: dict, mtl: dict, textures: dict) -> MeshPart:
    verts = np.asarray(g.get("vertices"), dtype=np.float64)
    if verts.ndim != 2 or verts.shape[1] != 3:
        raise _Malformed(f"vertices of shape {verts.shape}")
    faces = np.asarray(g.get("faces"), dtype=np.int64)
    faces = fan_triangulate(faces)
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
        colors = srgb_to_linear(np.asarray(colors), len(verts))
    mat = _material(ctx, matname, mtl, textures)
    if mat.texture is not None and uvs is None:
        ctx.warn(f"material '{mat.name}' has a texture but its faces have no UVs; rendered "
                 "untextured")
        mat.texture = None
    return MeshPart(name=matname or name, positions=verts, faces=faces, transform=np.eye(4),
                    cull_if_closed=True,
                    material=mat, normals=normals, uvs=uvs, colors=colors)
