"""The sprite sheet every writer reads (docs/sprites.md, "The sheet model").

A :class:`Sheet` is built once, by the renderer (``sprites.render_sheet``) or by a reader
(``atlas.from_json``), and never changed: trim (``trim.trimmed``) and scale (:func:`scaled`)
are functions from a sheet to a new sheet, and every writer (the JSON atlas, ``.aseprite``,
Godot, GIF / APNG previews, the buffer sheets) reads the one it is given.

- **layers**: sheet-sized arrays on the same rectangles, ``color`` (RGBA8) first, then the
  buffers asked for as ``buffers.encode`` makes them (``normal`` RGBA8, ``depth`` and ``ids``
  uint16); :meth:`Sheet.rgba_layers` shows the buffers as RGBA8 images (``.aseprite`` layers).
- **frames**: a rectangle in the sheet, where it sits in its untrimmed source (``offset``), the
  source size, its pivot (a fraction of the source size) and its time: ``start`` / ``end``
  seconds from the start of its clip. Every file's duration is derived from the time in that
  file's own unit (:func:`ticks`): the running sum of the durations is the clip's real time
  rounded, at every frame (83, 84, 83 ms at 12 fps), never a sum of rounded durations.
- **tags**: named, contiguous runs of frames that play as one animation (one per
  clip x direction); ``view`` on each frame says how it was rendered (pitch, yaw, clip, camera).

Writers never look at how the sheet was rendered, so another frame order, another clip structure
or another packer plugs in by building a ``Sheet``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ParamError


def ticks(seconds: float, per_second: int) -> int:
    """``seconds`` on a clock of ``per_second`` ticks, to the nearest tick (halves up): the
    running time a file stores at a frame boundary (ms: 1000, a GIF's centiseconds: 100)."""
    return int(math.floor(seconds * per_second + 0.5))


@dataclass(frozen=True)
class View:
    """How a frame was rendered: the camera's pitch and yaw, the direction's column, the clip
    (index into the scene's animations, None: a still), the frame within it, the animation time
    and the camera (``scene.camera.Camera``)."""

    pitch: float
    yaw: float
    direction: int = 0
    clip: int | None = None
    clip_frame: int = 0
    time: float = 0.0
    camera: object = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Frame:
    name: str
    rect: tuple[int, int, int, int]        # x, y, w, h in the sheet
    offset: tuple[int, int]                # where rect sits in the source (spriteSourceSize)
    source: tuple[int, int]                # untrimmed frame size (sourceSize)
    start: float                           # seconds from its clip's start
    end: float
    pivot: tuple[float, float] | None = None   # fraction of the source size, x right, y down
    view: View | None = None

    def duration(self, per_second: int = 1000) -> int:
        """The frame's length in ticks of ``per_second``: the difference of the rounded
        running times at its ends, so a clip's durations add up to its time at every frame."""
        return ticks(self.end, per_second) - ticks(self.start, per_second)

    @property
    def duration_ms(self) -> int:
        return self.duration(1000)

    @property
    def trimmed(self) -> bool:
        return tuple(self.rect[2:]) != tuple(self.source)


@dataclass(frozen=True)
class Tag:
    name: str
    first: int                              # frame indices, inclusive
    last: int
    loop: bool = True

    @property
    def frames(self) -> range:
        return range(self.first, self.last + 1)


@dataclass(frozen=True)
class ClipInfo:
    name: str
    frames: int
    times: tuple                            # animation times rendered (s)


@dataclass(frozen=True)
class SheetInfo:
    """How the sheet was made (the atlas's ``meta.pixelview`` block)."""

    directions: int
    pitches: tuple
    frames: int                             # rows per pitch: the frames of every clip
    animation: str | None
    clips: tuple                            # ClipInfo of each animated clip
    in_place: bool
    yaw0: float
    sprite_size: int                        # blocks, before any scale
    pixel_size: int


@dataclass(frozen=True, eq=False)
class Sheet:
    name: str
    layers: dict                            # name -> sheet-sized array, ``color`` first
    frames: tuple
    tags: tuple
    palette: np.ndarray | None = None       # n x 3 uint8 of the palette the sheet used
    depth_range: tuple = (0.0, 1.0)         # (near, far) of the ``depth`` layer's encoding
    info: SheetInfo | None = None
    scale: int = 1                          # screen pixels per sprite pixel (``--scale``)
    warnings: list = field(default_factory=list)   # e.g. a clip that moves nothing visible

    @property
    def image(self) -> np.ndarray:
        """The colour sheet, H x W x 4 uint8."""
        return self.layers["color"]

    @property
    def buffers(self) -> dict | None:
        """The encoded buffer sheets (``depth``, ``normal``, ``ids``), None if not rendered."""
        out = {k: v for k, v in self.layers.items() if k != "color"}
        return out or None

    @property
    def source_size(self) -> tuple[int, int]:
        """The canvas every frame fits: the largest source size."""
        return (max(f.source[0] for f in self.frames), max(f.source[1] for f in self.frames))

    def rgba_layers(self) -> dict:
        """Every layer as an RGBA8 image (``color`` first): see :func:`buffer_layers`."""
        return {"color": self.image, **buffer_layers(self.buffers)}

    def frame_image(self, i: int) -> np.ndarray:
        """Frame ``i`` of the colour layer at its untrimmed source size (transparent around a
        trimmed rectangle)."""
        f = self.frames[i]
        x, y, w, h = f.rect
        out = np.zeros((f.source[1], f.source[0], 4), np.uint8)
        out[f.offset[1]:f.offset[1] + h, f.offset[0]:f.offset[0] + w] = \
            self.image[y:y + h, x:x + w]
        return out


def scaled(sheet: Sheet, k: int) -> Sheet:
    """The sheet at an integer nearest-neighbour upscale (what ``--scale`` writes): every
    layer's pixels repeated, rectangles, offsets and sizes times ``k``; pivots (fractions) and
    times as they were."""
    if k < 1 or int(k) != k:
        raise ParamError(f"scale must be a positive integer, not {k!r}")
    if k == 1:
        return sheet
    k = int(k)

    def up(a):
        return np.repeat(np.repeat(a, k, axis=0), k, axis=1)

    frames = tuple(replace(f, rect=tuple(v * k for v in f.rect),
                           offset=(f.offset[0] * k, f.offset[1] * k),
                           source=(f.source[0] * k, f.source[1] * k)) for f in sheet.frames)
    return replace(sheet, layers={n: up(a) for n, a in sheet.layers.items()}, frames=frames,
                   scale=sheet.scale * k)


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


def colour_table(sheet: Sheet, frames=None, limit: int = 255):
    """An exact colour table for ``frames`` (default all) of the colour layer: the palette's
    colours in the palette's order, then any other opaque colour the frames hold (the outline
    colour), then one transparent entry. Returns (table n x 4 uint8, transparent index,
    {rgba bytes: index}); ParamError past ``limit`` colours (a GIF holds 256)."""
    frames = range(len(sheet.frames)) if frames is None else frames
    seen = []
    for i in frames:
        x, y, w, h = sheet.frames[i].rect
        px = sheet.image[y:y + h, x:x + w].reshape(-1, 4)
        seen.append(px[px[:, 3] > 0])
    px = np.concatenate(seen) if seen else np.zeros((0, 4), np.uint8)
    colours = np.unique(px, axis=0) if len(px) else np.zeros((0, 4), np.uint8)
    table = []
    index = {}
    if sheet.palette is not None:
        for c in sheet.palette:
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
        raise ParamError(f"{sheet.name}: {len(table)} colours do not fit an indexed colour "
                         f"table of {limit} + transparency: use a palette (--palette) or "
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
