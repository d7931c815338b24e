"""``--trim``: every frame cut to the bounding box of its opaque pixels and the sheet repacked
(docs/sprites.md, "Trim and pivot").

The atlas keeps TexturePacker's / Aseprite's meaning: ``frame`` is the trimmed rectangle in
the packed sheet, ``spriteSourceSize`` where it sits in the untrimmed frame, ``sourceSize`` the
untrimmed size (one size for every frame of a sheet, so every clip and direction has the same
frame size and the pivot keeps its place). A fully transparent frame keeps one transparent
pixel. Packing is shelves in frame order, as wide as the untrimmed sheet, so it is
deterministic. Every layer (the buffer sheets too) is cut on exactly the same rectangles. A
function from sheet to sheet: the sheet it is given stays as it was.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .sheet import Sheet


def _bbox(alpha: np.ndarray) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(alpha)
    if len(xs) == 0:
        return 0, 0, 1, 1
    return int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), \
        int(ys.max() - ys.min() + 1)


def trimmed(sheet: Sheet) -> Sheet:
    """``sheet`` with every frame cut to its opaque pixels and repacked (every layer on the
    same rectangles)."""
    width = sheet.image.shape[1]
    plan = []                      # (src x, y, w, h), (dst x, y)
    frames = []
    x = y = row_h = 0
    for f in sheet.frames:
        fx, fy, fw, fh = f.rect
        bx, by, w, h = _bbox(sheet.image[fy:fy + fh, fx:fx + fw, 3] > 0)
        if x + w > width:
            x, y, row_h = 0, y + row_h, 0
        plan.append(((fx + bx, fy + by, w, h), (x, y)))
        frames.append(replace(f, rect=(x, y, w, h), offset=(f.offset[0] + bx, f.offset[1] + by)))
        x += w
        row_h = max(row_h, h)
    W = max([dx + s[2] for s, (dx, _) in plan] + [1])
    H = max([dy + s[3] for s, (_, dy) in plan] + [1])

    def repack(a):
        out = np.zeros((H, W) + a.shape[2:], a.dtype)
        for (sx, sy, w, h), (dx, dy) in plan:
            out[dy:dy + h, dx:dx + w] = a[sy:sy + h, sx:sx + w]
        return out

    return replace(sheet, layers={n: repack(a) for n, a in sheet.layers.items()},
                   frames=tuple(frames))
