"""glTF materials and textures: base colour factor / texture (metallic-roughness or
KHR_materials_pbrSpecularGlossiness), alpha mode, ``KHR_texture_transform``, images from
``data:`` URIs, files beside the model or buffer views (KTX2 / Basis warned and dropped)."""

from __future__ import annotations

import numpy as np

from ..images import decode_texture
from ...model import Material
from ..resolve import ResolveError, decode_data_uri, is_data_uri
from .accessors import buffer_view
from .document import Bad, Doc, hkey

ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")

def material(doc: Doc, mi):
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
