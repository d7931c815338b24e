"""OBJ materials: the ``.mtl`` libraries an OBJ names, read through the folder-restricted
resolver (texture sizes checked before decoding), and the :class:`~.model.Material` of a
``usemtl`` name. Used by both OBJ paths (:mod:`.obj`, :mod:`.obj_plain`)."""

from __future__ import annotations

import numpy as np

from .images import decode_texture
from ..model import Material
from .resolve import ResolveError
from .text import decode_text

# map_Kd options and their argument counts (MTL spec)
_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1, "-type": 1}


def read_materials(ctx, libs: list, used: list) -> dict:
    """The materials of the ``mtllib`` lines ``libs`` (as written), with the warnings about
    them and about the ``usemtl`` names ``used`` (sorted) they do not define."""
    mtl, loaded = _read_libraries(ctx, [lib.strip() for lib in libs if lib.strip()])
    if used and not libs:
        shown = ", ".join(used[:4]) + (", ..." if len(used) > 4 else "")
        ctx.warn(f"faces use materials ({shown}) but the file names no material library; "
                 "default material used")
    for name in used:
        if name not in mtl and loaded:
            ctx.warn(f"material '{name}' is not defined in the material library; default used")
    return mtl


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


def material(ctx, name, mtl: dict, textures: dict) -> Material:
    """The Material of ``usemtl`` name ``name`` (default without it), its texture decoded once
    per file name into ``textures``."""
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
