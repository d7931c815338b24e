"""``pixelview sprites --format``: which files a sheet becomes (docs/sprites.md).

    png       SHEET.png + SHEET.json (Aseprite-style JSON hash atlas), buffers beside it
    aseprite  SHEET.aseprite (layers = colour + buffers, one tag per clip x direction)
    godot     SHEET.tres, Godot 4 SpriteFrames over SHEET.png (+ CanvasTexture with normals)
    godot3    SHEET.godot3.tres, the Godot 3 variant
    gif       SHEET.TAG.gif, one looping preview per tag, exact palette colours
    apng      SHEET.TAG.apng, the same as animated PNG (any colours, alpha)

``godot`` / ``godot3`` read the PNG sheet, so they write it too.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ...buffers import buffer_paths
from ...errors import ParamError
from . import aseprite, json_atlas as atlas, godot, preview
from ..sheet import Sheet, scaled

FORMATS = ("png", "aseprite", "godot", "godot3", "gif", "apng")
TIPS = {
    "png": "the sheet PNG + its Aseprite-style JSON atlas",
    "aseprite": "an .aseprite file: a layer per buffer, a tag per view, frame durations",
    "godot": "a Godot 4 SpriteFrames .tres over the sheet (CanvasTexture with normals)",
    "godot3": "the Godot 3 SpriteFrames variant",
    "gif": "one looping GIF per view, the palette's exact colours",
    "apng": "one looping animated PNG per view",
}


def parse_formats(values) -> tuple[str, ...]:
    """``['png,gif', 'aseprite']`` -> ('png', 'gif', 'aseprite'); ParamError on an unknown
    one."""
    out = []
    for v in values or ["png"]:
        for f in str(v).lower().replace(" ", "").split(","):
            if not f:
                continue
            if f not in FORMATS:
                raise ParamError(f"unknown sprite format '{f}' (choose from "
                                 f"{', '.join(FORMATS)})")
            if f not in out:
                out.append(f)
    return tuple(out) or ("png",)


def output_paths(path, formats) -> list[Path]:
    """The fixed-name files (not the per-tag previews) a sheet at ``path`` writes."""
    path = Path(path)
    out = []
    if "png" in formats or "godot" in formats or "godot3" in formats:
        out += [path, path.with_suffix(".json")]
    if "aseprite" in formats:
        out.append(path.with_suffix(".aseprite"))
    if "godot" in formats:
        out.append(path.with_suffix(".tres"))
    if "godot3" in formats:
        out.append(path.with_suffix(".godot3.tres"))
    return out


def write_formats(sheet: Sheet, path, params, formats, scale: int = 1,
                  name: str | None = None) -> list:
    """Write ``sheet`` at ``path`` in every format asked, at ``scale`` (``name``: the sheet's
    name in messages, default its own). Returns the paths."""
    path = Path(path)
    formats = parse_formats(formats)
    sheet = scaled(sheet if name is None else replace(sheet, name=name), scale)
    # every refusal before the first file: a sheet is written in all its formats or none
    if "gif" in formats:
        preview.check_gif(sheet)
    if "aseprite" in formats:
        aseprite.check(sheet)
    written = []
    if "png" in formats or "godot" in formats or "godot3" in formats:
        written += atlas.write(sheet, path, params)
    if "aseprite" in formats:
        written.append(aseprite.write(sheet, path.with_suffix(".aseprite")))
    normal = buffer_paths(path)["normal"] if sheet.buffers is not None else None
    if "godot" in formats:
        written.append(godot.write(sheet, path.with_suffix(".tres"), path, normal, version=4))
    if "godot3" in formats:
        written.append(godot.write(sheet, path.with_suffix(".godot3.tres"), path, normal,
                                   version=3))
    if "gif" in formats:
        written += preview.write_gifs(sheet, path.with_suffix(""))
    if "apng" in formats:
        written += preview.write_apngs(sheet, path.with_suffix(""))
    if not written:
        raise ParamError("no sprite format to write")
    return written
