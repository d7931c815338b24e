"""A ``.aseprite`` file from a :class:`~.sheet.Sheet`, written from Aseprite's documented format
(``docs/ase-file-specs.md`` in the Aseprite repository; little-endian, zlib-compressed cels).

One frame per sheet frame (its duration in the frame header), one layer per exported buffer
(``color`` visible at the bottom, then ``normal`` / ``depth`` / ``ids`` hidden above it, RGBA
only: a normal map is no indexed image), one cel per layer and frame at the frame's trim offset,
one tag per ``Tag``. With a palette and only the colour layer, the sprite is indexed
(8 bpp): the colour table is the palette (then any other colour the frames hold, such as the
outline colour) and one transparent entry, named in the header; else it is RGBA (32 bpp) with
the palette still stored as the sprite's palette.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

from ...errors import ParamError
from ...image_files import write_bytes
from ..sheet import Sheet, colour_table, indexed

MAGIC, FRAME_MAGIC = 0xA5E0, 0xF1FA
LAYER, CEL, TAGS, PALETTE = 0x2004, 0x2005, 0x2018, 0x2019
TAG_COLOUR = (0x50, 0x8c, 0xd8)


def _string(text: str) -> bytes:
    b = text.encode("utf-8")
    return struct.pack("<H", len(b)) + b


def _chunk(kind: int, data: bytes) -> bytes:
    return struct.pack("<IH", 6 + len(data), kind) + data


def _layer(name: str, visible: bool) -> bytes:
    flags = (1 if visible else 0) | 2                     # visible, editable
    return _chunk(LAYER, struct.pack("<HHHHHHB3x", flags, 0, 0, 0, 0, 0, 255) + _string(name))


def _cel(layer: int, x: int, y: int, pixels: np.ndarray) -> bytes:
    h, w = pixels.shape[:2]
    head = struct.pack("<HhhBHh5x", layer, x, y, 255, 2, 0) + struct.pack("<HH", w, h)
    return _chunk(CEL, head + zlib.compress(np.ascontiguousarray(pixels).tobytes(), 9))


def _tags(sheet: Sheet) -> bytes:
    out = struct.pack("<H8x", len(sheet.tags))
    for t in sheet.tags:
        out += struct.pack("<HHBH6x3Bx", t.first, t.last, 0, 0 if t.loop else 1, *TAG_COLOUR)
        out += _string(t.name)
    return _chunk(TAGS, out)


def _palette(table: np.ndarray) -> bytes:
    out = struct.pack("<III8x", len(table), 0, len(table) - 1)
    for r, g, b, a in table:
        out += struct.pack("<H4B", 0, int(r), int(g), int(b), int(a))
    return _chunk(PALETTE, out)


def _frame(chunks: list[bytes], duration_ms: int) -> bytes:
    body = b"".join(chunks)
    n = len(chunks)
    return struct.pack("<IHHH2xI", 16 + len(body), FRAME_MAGIC, min(n, 0xFFFF),
                       int(duration_ms), n) + body


def check(sheet: Sheet) -> None:
    """ParamError when ``sheet`` does not fit the format's 16-bit fields."""
    W, H = sheet.source_size
    if W > 65535 or H > 65535 or len(sheet.frames) > 65535:
        raise ParamError(f"{sheet.name}: {W}x{H} pixels, {len(sheet.frames)} frames: too "
                         "large for an .aseprite file (16-bit sizes and frame counts)")


def encode(sheet: Sheet) -> bytes:
    """The file's bytes."""
    check(sheet)
    W, H = sheet.source_size
    layers = sheet.rgba_layers()
    names = list(layers)
    want_indexed = sheet.palette is not None and names == ["color"]
    table = transparent = index = None
    if want_indexed:
        try:
            table, transparent, index = colour_table(sheet)
        except ParamError:
            want_indexed = False
    if table is None and sheet.palette is not None:
        table = np.concatenate([sheet.palette,
                                np.full((len(sheet.palette), 1), 255, np.uint8)], axis=1)
    depth = 8 if want_indexed else 32
    frames = []
    for i, f in enumerate(sheet.frames):
        chunks = []
        if i == 0:
            if table is not None:
                chunks.append(_palette(table))
            chunks += [_layer(n, n == "color") for n in names]
            if sheet.tags:
                chunks.append(_tags(sheet))
        x, y, w, h = f.rect
        for li, n in enumerate(names):
            px = layers[n][y:y + h, x:x + w]
            if want_indexed:
                px = indexed(px, index, transparent)
            chunks.append(_cel(li, f.offset[0], f.offset[1], px))
        frames.append(_frame(chunks, f.duration_ms))
    body = b"".join(frames)
    ncol = 0 if table is None else len(table)
    header = struct.pack("<IHHHHHIHIIB3xHBBhhHH84x", 128 + len(body), MAGIC, len(sheet.frames),
                         W, H, depth, 1,
                         sheet.frames[0].duration_ms if sheet.frames else 100, 0,
                         0, transparent if want_indexed else 0,
                         ncol if ncol < 256 else 0, 1, 1, 0, 0, 0, 0)
    assert len(header) == 128
    return header + body


def write(sheet: Sheet, path) -> "Path":
    return write_bytes(path, encode(sheet))
