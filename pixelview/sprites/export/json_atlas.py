"""The sheet PNG and its JSON atlas (``SHEET.json``), written from a :class:`~.sheet.Sheet`, and
read back into one (docs/sprites.md).

The atlas is Aseprite's "JSON hash" format (also read by TexturePacker loaders: Phaser, PixiJS,
Godot importers): ``frames`` by name with ``frame`` / ``spriteSourceSize`` / ``sourceSize`` /
``duration`` (ms: the running sum is the clip's time rounded to the ms at every frame) /
``pivot`` (a fraction of the source size), ``meta.frameTags`` one tag per clip x direction,
plus a ``meta.pixelview`` block (directions, pitches, clips, palette, buffer depth range).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...buffers import write_arrays
from ...color import to_codes
from ...image_files import write_image, write_text
from ..sheet import ClipInfo, Frame, Sheet, SheetInfo, Tag

DEPTH_ENCODING = "1 + round(65534 (far - z) / (far - near))"


def _frame_json(f: Frame) -> dict:
    x, y, w, h = f.rect
    out = {"frame": {"x": x, "y": y, "w": w, "h": h},
           "rotated": False, "trimmed": f.trimmed,
           "spriteSourceSize": {"x": f.offset[0], "y": f.offset[1], "w": w, "h": h},
           "sourceSize": {"w": f.source[0], "h": f.source[1]},
           "duration": f.duration_ms}
    if f.pivot is not None:
        out["pivot"] = {"x": round(f.pivot[0], 6), "y": round(f.pivot[1], 6)}
    return out


def _info_json(sheet: Sheet) -> dict:
    i = sheet.info
    out = {"directions": i.directions, "pitches": list(i.pitches), "frames": i.frames,
           "animation": i.animation,
           "clips": [{"name": c.name, "frames": c.frames,
                      "times": [round(t, 6) for t in c.times]} for c in i.clips],
           "in_place": i.in_place, "yaw0": i.yaw0, "sprite_size": i.sprite_size,
           "pixel_size": i.pixel_size,
           "palette": None if sheet.palette is None else
           [f"{r:02x}{g:02x}{b:02x}" for r, g, b in sheet.palette.astype(int)]}
    if sheet.buffers is not None:
        near, far = sheet.depth_range
        out["depth"] = {"near": near, "far": far, "background": 0, "encoding": DEPTH_ENCODING}
    return out


def to_json(sheet: Sheet, image: str = "") -> dict:
    """The atlas of ``sheet`` (``image``: the sheet PNG's file name, as the atlas names it)."""
    H, W = sheet.image.shape[:2]
    meta = {"app": "pixelview", "version": "1", "image": image, "format": "RGBA8888",
            "size": {"w": int(W), "h": int(H)}, "scale": str(sheet.scale),
            "frameTags": [{"name": t.name, "from": t.first, "to": t.last,
                           "direction": "forward",
                           # Aseprite's field: "0" = loop forever, "1" = play once
                           "repeat": "0" if t.loop else "1"} for t in sheet.tags],
            "layers": [], "slices": []}
    if sheet.info is not None:
        meta["pixelview"] = _info_json(sheet)
    return {"frames": {f.name: _frame_json(f) for f in sheet.frames}, "meta": meta}


def from_json(name: str, image: np.ndarray, atlas: dict, buffers: dict | None = None,
              palette=None) -> Sheet:
    """The sheet of an atlas in pixelview's Aseprite-style JSON (frames in order,
    ``meta.frameTags`` from / to, optional ``pivot``) over its colour sheet ``image``, the
    encoded ``buffers`` and ``palette`` (n x 3, 0..1). Frame times are the running sums of the
    durations within each tag (a frame in no tag starts at 0)."""
    tags = tuple(Tag(t["name"], int(t["from"]), int(t["to"]),
                     t.get("repeat", "0") in ("0", 0)) for t in atlas["meta"]["frameTags"])
    entries = list(atlas["frames"].items())
    start_ms = [0] * len(entries)
    done = set()
    for t in tags:
        run = 0
        for i in t.frames:
            if i in done or i >= len(entries):
                continue
            start_ms[i] = run
            run += int(entries[i][1]["duration"])
            done.add(i)
    frames = []
    for (key, fr), s in zip(entries, start_ms):
        r, o, src = fr["frame"], fr["spriteSourceSize"], fr["sourceSize"]
        piv = fr.get("pivot")
        frames.append(Frame(
            name=key, rect=(r["x"], r["y"], r["w"], r["h"]), offset=(o["x"], o["y"]),
            source=(src["w"], src["h"]), start=s / 1000.0,
            end=(s + int(fr["duration"])) / 1000.0,
            pivot=None if piv is None else (piv["x"], piv["y"])))
    pal = None
    if palette is not None and len(palette):
        pal = to_codes(np.asarray(palette, np.float64)).reshape(-1, 3)
    layers = {"color": np.ascontiguousarray(image), **(buffers or {})}
    info = _info(atlas["meta"].get("pixelview"))
    depth = (atlas["meta"].get("pixelview") or {}).get("depth") or {}
    return Sheet(name=name, layers=layers, frames=tuple(frames), tags=tags, palette=pal,
                 depth_range=(depth.get("near", 0.0), depth.get("far", 1.0)), info=info,
                 scale=int(atlas["meta"].get("scale", 1)))


def _info(pv: dict | None) -> SheetInfo | None:
    if not pv:
        return None
    return SheetInfo(pv["directions"], tuple(pv["pitches"]), pv["frames"], pv["animation"],
                     tuple(ClipInfo(c["name"], c["frames"], tuple(c["times"]))
                           for c in pv["clips"]),
                     pv["in_place"], pv["yaw0"], pv["sprite_size"], pv["pixel_size"])


def write(sheet: Sheet, path, params) -> list[Path]:
    """The sheet PNG (``params`` embedded), its atlas ``.json`` and, if rendered, the buffer
    sheets, all at the sheet's own size (scale it first: ``sheet.scaled``). Returns the paths
    written."""
    path = Path(path)
    written = [write_image(path, sheet.image, params)]
    written.append(write_text(path.with_suffix(".json"),
                              json.dumps(to_json(sheet, path.name), indent=1) + "\n"))
    if sheet.buffers is not None:
        written += write_arrays(path, sheet.buffers, *sheet.depth_range)
    return written
