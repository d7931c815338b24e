"""``--trim``: every frame cut to the bounding box of its opaque pixels and the sheet repacked
(docs/sprites.md, "Trim and pivot").

The atlas keeps TexturePacker's / Aseprite's meaning: ``frame`` is the trimmed rectangle in
the packed sheet, ``spriteSourceSize`` where it sits in the untrimmed frame, ``sourceSize`` the
untrimmed size (one size for every frame of a sheet, so every clip and direction has the same
frame size and the pivot keeps its place). A fully transparent frame keeps one transparent
pixel. Packing is shelves in frame order, as wide as the untrimmed sheet, so it is
deterministic. The buffer sheets are cut on exactly the same rectangles.
"""

from __future__ import annotations

import numpy as np


def _bbox(alpha: np.ndarray) -> tuple[int, int, int, int]:
    ys, xs = np.nonzero(alpha)
    if len(xs) == 0:
        return 0, 0, 1, 1
    return int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), \
        int(ys.max() - ys.min() + 1)


def trim_sheet(sheet):
    """A trimmed, repacked copy of ``sprites.Sheet`` ``sheet``."""
    import copy

    atlas = copy.deepcopy(sheet.atlas)
    frames = atlas["frames"]
    width = sheet.image.shape[1]
    plan = []                      # (src x, y, w, h), (dst x, y)
    x = y = row_h = 0
    for fr in frames.values():
        r = fr["frame"]
        cell = sheet.image[r["y"]:r["y"] + r["h"], r["x"]:r["x"] + r["w"], 3]
        bx, by, w, h = _bbox(cell > 0)
        if x + w > width:
            x, y, row_h = 0, y + row_h, 0
        plan.append(((r["x"] + bx, r["y"] + by, w, h), (x, y)))
        fr["frame"] = {"x": x, "y": y, "w": w, "h": h}
        src = fr["spriteSourceSize"]
        fr["spriteSourceSize"] = {"x": src["x"] + bx, "y": src["y"] + by, "w": w, "h": h}
        fr["trimmed"] = (w, h) != (fr["sourceSize"]["w"], fr["sourceSize"]["h"])
        x += w
        row_h = max(row_h, h)
    W = max([dx + s[2] for s, (dx, _) in plan] + [1])
    H = max([dy + s[3] for s, (_, dy) in plan] + [1])

    def repack(a):
        out = np.zeros((H, W) + a.shape[2:], a.dtype)
        for (sx, sy, w, h), (dx, dy) in plan:
            out[dy:dy + h, dx:dx + w] = a[sy:sy + h, sx:sx + w]
        return out

    atlas["meta"]["size"] = {"w": W, "h": H}
    out = copy.copy(sheet)
    out.image = repack(sheet.image)
    out.atlas = atlas
    if sheet.buffers is not None:
        out.buffers = {k: repack(v) for k, v in sheet.buffers.items()}
    return out
