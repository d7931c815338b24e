"""An independent ``.aseprite`` reader for the tests and scripts/sprite_images.py, written from
Aseprite's docs/ase-file-specs.md and sharing no code with pixelview/sprites/export/aseprite.py: it
walks the bytes with a cursor, honours the chunk sizes it reads, and composes every frame of
every layer back into full-canvas RGBA images (indexed sprites through their palette)."""

from __future__ import annotations

import zlib

import numpy as np


class Cursor:
    def __init__(self, data: bytes, pos: int = 0) -> None:
        self.data, self.pos = data, pos

    def take(self, n: int) -> bytes:
        if self.pos + n > len(self.data):
            raise ValueError(f"read past the end at {self.pos} (+{n})")
        b = self.data[self.pos:self.pos + n]
        self.pos += n
        return b

    def uint(self, n: int) -> int:
        return int.from_bytes(self.take(n), "little", signed=False)

    def sint(self, n: int) -> int:
        return int.from_bytes(self.take(n), "little", signed=True)

    def string(self) -> str:
        return self.take(self.uint(2)).decode("utf-8")


def read(path) -> dict:
    data = open(path, "rb").read()
    c = Cursor(data)
    size = c.uint(4)
    assert size == len(data), (size, len(data))
    assert c.uint(2) == 0xA5E0
    nframes, width, height, depth = c.uint(2), c.uint(2), c.uint(2), c.uint(2)
    flags = c.uint(4)
    c.uint(2)                     # speed (deprecated)
    c.take(8)
    transparent = c.uint(1)
    c.take(3)
    ncolours = c.uint(2)
    c.pos = 128
    out = {"width": width, "height": height, "depth": depth, "flags": flags,
           "transparent": transparent, "ncolours": ncolours, "layers": [], "frames": [],
           "tags": [], "palette": None}
    for _ in range(nframes):
        start = c.pos
        fbytes = c.uint(4)
        assert c.uint(2) == 0xF1FA
        old_chunks = c.uint(2)
        duration = c.uint(2)
        c.take(2)
        new_chunks = c.uint(4)
        nchunks = new_chunks or old_chunks
        cels = {}
        for _ in range(nchunks):
            cstart = c.pos
            csize, ctype = c.uint(4), c.uint(2)
            body = Cursor(data, c.pos)
            if ctype == 0x2004:
                lflags, ltype, _child = body.uint(2), body.uint(2), body.uint(2)
                body.take(6)
                opacity = body.uint(1)
                body.take(3)
                out["layers"].append({"name": body.string(), "visible": bool(lflags & 1),
                                      "type": ltype, "opacity": opacity})
            elif ctype == 0x2005:
                layer, x, y = body.uint(2), body.sint(2), body.sint(2)
                body.uint(1)
                kind = body.uint(2)
                body.take(7)
                assert kind == 2, kind                      # compressed image
                w, h = body.uint(2), body.uint(2)
                raw = zlib.decompress(data[body.pos:cstart + csize])
                bpp = depth // 8
                assert len(raw) == w * h * bpp
                cels[layer] = (x, y, np.frombuffer(raw, np.uint8).reshape(h, w, bpp))
            elif ctype == 0x2018:
                n = body.uint(2)
                body.take(8)
                for _ in range(n):
                    a, b, direction = body.uint(2), body.uint(2), body.uint(1)
                    repeat = body.uint(2)
                    body.take(6)
                    body.take(3)
                    body.take(1)
                    out["tags"].append({"from": a, "to": b, "direction": direction,
                                        "repeat": repeat, "name": body.string()})
            elif ctype == 0x2019:
                total, first, last = body.uint(4), body.uint(4), body.uint(4)
                body.take(8)
                pal = np.zeros((total, 4), np.uint8)
                for i in range(first, last + 1):
                    eflags = body.uint(2)
                    pal[i] = list(body.take(4))
                    if eflags & 1:
                        body.string()
                out["palette"] = pal
            c.pos = cstart + csize
        assert c.pos == start + fbytes, (c.pos, start, fbytes)
        out["frames"].append({"duration": duration, "cels": cels})
    return out


def frame_rgba(ase: dict, frame: int, layer: int) -> np.ndarray:
    """Frame ``frame`` of layer ``layer`` as a full-canvas RGBA uint8 image."""
    img = np.zeros((ase["height"], ase["width"], 4), np.uint8)
    cel = ase["frames"][frame]["cels"].get(layer)
    if cel is None:
        return img
    x, y, px = cel
    if ase["depth"] == 8:
        pal = ase["palette"].copy()
        pal[ase["transparent"]] = 0
        px = pal[px[..., 0]]
    h, w = px.shape[:2]
    img[y:y + h, x:x + w] = px
    return img
