"""The generic description of a sprite sheet that every writer reads (docs/sprites.md).

A sheet is layers of the same size (``color`` first, then the buffers asked for: ``normal``,
``depth``, ``ids``, each RGBA8 on exactly the colour sheet's rectangles), frames (a rectangle in
the sheet, where it sits in its untrimmed source, the source size, a duration and a pivot) and
tags (a named, contiguous run of frames that plays as one animation: today one per
clip x direction). Writers never look at how the sheet was rendered, so another frame order,
another clip structure or another packer plugs in by building a ``SheetDesc``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from ..color import to_codes
from ..errors import ParamError


@dataclass(frozen=True)
class FrameDesc:
    name: str
    rect: tuple[int, int, int, int]        # x, y, w, h in the sheet
    offset: tuple[int, int]                # where rect sits in the source (spriteSourceSize)
    source: tuple[int, int]                # untrimmed frame size (sourceSize)
    duration_ms: int
    pivot: tuple[float, float] | None = None   # source pixels, x right, y down


@dataclass(frozen=True)
class TagDesc:
    name: str
    first: int                              # frame indices, inclusive
    last: int
    loop: bool = True

    @property
    def frames(self) -> range:
        return range(self.first, self.last + 1)


@dataclass
class SheetDesc:
    name: str
    layers: dict                            # layer name -> H x W x 4 uint8 (``color`` first)
    frames: list[FrameDesc]
    tags: list[TagDesc]
    palette: np.ndarray | None = None       # n x 3 uint8 of the palette the sheet used
    notes: dict = field(default_factory=dict)

    @property
    def color(self) -> np.ndarray:
        return self.layers["color"]

    @property
    def source_size(self) -> tuple[int, int]:
        """The canvas every frame fits: the largest source size."""
        return (max(f.source[0] for f in self.frames), max(f.source[1] for f in self.frames))

    def frame_image(self, i: int, layer: str = "color") -> np.ndarray:
        """Frame ``i`` of ``layer`` at its untrimmed source size (transparent around a trimmed
        rectangle)."""
        f = self.frames[i]
        x, y, w, h = f.rect
        out = np.zeros((f.source[1], f.source[0], 4), np.uint8)
        out[f.offset[1]:f.offset[1] + h, f.offset[0]:f.offset[0] + w] = \
            self.layers[layer][y:y + h, x:x + w]
        return out


def safe_name(text: str) -> str:
    """A tag name as a file name part: spaces to ``_``, nothing but ``[A-Za-z0-9+._-]``."""
    return re.sub(r"[^A-Za-z0-9+._-]", "_", text.strip()) or "tag"


def buffer_layers(buffers: dict | None) -> dict:
    """The sheet's encoded buffers (``buffers.encode``) as RGBA8 layers: normal as written;
    depth as grey = the 16-bit value's high byte, alpha = coverage; ids as R = low byte,
    G = high byte of the 16-bit ID, alpha = coverage."""
    if not buffers:
        return {}
    out = {"normal": buffers["normal"]}
    d = buffers["depth"]
    cov = np.where(d > 0, 255, 0).astype(np.uint8)
    g = (d >> 8).astype(np.uint8)
    out["depth"] = np.stack([g, g, g, cov], axis=-1)
    ids = buffers["ids"]
    out["ids"] = np.stack([(ids & 255).astype(np.uint8), (ids >> 8).astype(np.uint8),
                           np.zeros_like(cov), cov], axis=-1)
    if "lines" in buffers:          # issue 20: grey 128 inner, 255 outer, alpha = line
        g = buffers["lines"]
        out["lines"] = np.stack([g, g, g, np.where(g > 0, 255, 0).astype(np.uint8)], axis=-1)
    return out


def from_atlas(name: str, image: np.ndarray, atlas: dict, buffers: dict | None = None,
               palette=None) -> SheetDesc:
    """The description of a sheet whose atlas is pixelview's Aseprite-style JSON (frames in
    order, ``meta.frameTags`` from/to, optional ``pivot`` normalised to the source size)."""
    frames = []
    for key, fr in atlas["frames"].items():
        r, s, src = fr["frame"], fr["spriteSourceSize"], fr["sourceSize"]
        piv = fr.get("pivot")
        frames.append(FrameDesc(
            name=key, rect=(r["x"], r["y"], r["w"], r["h"]), offset=(s["x"], s["y"]),
            source=(src["w"], src["h"]), duration_ms=int(fr["duration"]),
            pivot=None if piv is None else (piv["x"] * src["w"], piv["y"] * src["h"])))
    tags = [TagDesc(t["name"], int(t["from"]), int(t["to"]), t.get("repeat", "0") in ("0", 0))
            for t in atlas["meta"]["frameTags"]]
    pal = None
    if palette is not None and len(palette):
        pal = to_codes(np.asarray(palette, np.float64)).reshape(-1, 3)
    layers = {"color": np.ascontiguousarray(image)}
    layers.update(buffer_layers(buffers))
    return SheetDesc(name=name, layers=layers, frames=frames, tags=tags, palette=pal)


def scaled(desc: SheetDesc, k: int) -> SheetDesc:
    """The description at an integer nearest-neighbour upscale (what ``--scale`` writes)."""
    if k == 1:
        return desc

    def up(a):
        return np.repeat(np.repeat(a, k, axis=0), k, axis=1)

    frames = [FrameDesc(f.name, tuple(v * k for v in f.rect), (f.offset[0] * k, f.offset[1] * k),
                        (f.source[0] * k, f.source[1] * k), f.duration_ms,
                        None if f.pivot is None else (f.pivot[0] * k, f.pivot[1] * k))
              for f in desc.frames]
    return SheetDesc(desc.name, {n: up(a) for n, a in desc.layers.items()}, frames,
                     list(desc.tags), desc.palette, dict(desc.notes))


def colour_table(desc: SheetDesc, frames=None, limit: int = 255):
    """An exact colour table for ``frames`` (default all) of the colour layer: the palette's
    colours in the palette's order, then any other opaque colour the frames hold (the outline
    colour), then one transparent entry. Returns (table n x 4 uint8, transparent index,
    {rgba bytes: index}); ParamError past ``limit`` colours (a GIF holds 256)."""
    frames = range(len(desc.frames)) if frames is None else frames
    seen = []
    for i in frames:
        x, y, w, h = desc.frames[i].rect
        px = desc.color[y:y + h, x:x + w].reshape(-1, 4)
        seen.append(px[px[:, 3] > 0])
    px = np.concatenate(seen) if seen else np.zeros((0, 4), np.uint8)
    colours = np.unique(px, axis=0) if len(px) else np.zeros((0, 4), np.uint8)
    table = []
    index = {}
    if desc.palette is not None:
        for c in desc.palette:
            key = bytes([*c, 255])
            if key not in index:
                index[key] = len(table)
                table.append((*c, 255))
    for c in colours:
        key = bytes(c)
        if key not in index:
            index[key] = len(table)
            table.append(tuple(c))
    if len(table) > limit:
        raise ParamError(f"{desc.name}: {len(table)} colours do not fit an indexed colour table "
                         f"of {limit} + transparency: use a palette (--palette) or "
                         "--format apng")
    transparent = len(table)
    table.append((0, 0, 0, 0))
    return np.array(table, np.uint8), transparent, index


def indexed(rgba: np.ndarray, index: dict, transparent: int) -> np.ndarray:
    """``rgba`` (h x w x 4) as indices into a ``colour_table``; alpha 0 -> transparent."""
    flat = rgba.reshape(-1, 4)
    out = np.full(len(flat), transparent, np.uint8)
    keys = np.ascontiguousarray(flat).view(np.dtype((np.void, 4))).ravel()
    uniq, first, inv = np.unique(keys, return_index=True, return_inverse=True)
    lut = np.array([transparent if flat[k, 3] == 0 else index[u.tobytes()]
                    for u, k in zip(uniq, first)], np.uint8)
    out[:] = lut[inv.ravel()]
    return out.reshape(rgba.shape[:2])
