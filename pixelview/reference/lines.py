"""Float64 twin of the line stage (issue 20; docs/lines.md; GPU: passes/lines.py,
shaders/lines_*.frag): on the block grid, the outline blocks classified outer / inner, the
classes switched on or off, the pixel-perfect thinning, and the colours the composite gives
them (fixed per class, or sel-out: the bordering fill darkened in OKLab).

Arrays are block grids with row 0 = texel row 0 (the image top), column 0 = the left block.
``key``: the region of each block: -1 = background (centre not covered), else the object id
(0 on an input without ids). ``depth``: the linear depth of the block centre (None: no depth).
"""

from __future__ import annotations

import numpy as np

from ..params_art import ROUNDS, SUBFIELDS

#: (dy, dx) of the 4 neighbours in the order every rule visits them: right, left, up, down
#: ('up' = the previous texel row); the GPU shaders use the same order
N4 = ((0, 1), (0, -1), (-1, 0), (1, 0))


def _at(a, y, x, fill):
    H, W = a.shape[:2]
    return a[y, x] if 0 <= y < H and 0 <= x < W else fill


def classify(line, key, depth=None) -> np.ndarray:
    """Outer (True) / inner (False) of every block (meaningful on line blocks): outer where the
    block is background, has a background 4-neighbour, or a 4-neighbour of another object that
    is farther (larger depth; without depth: any other object)."""
    H, W = line.shape
    outer = np.zeros((H, W), bool)
    for y in range(H):
        for x in range(W):
            if not line[y, x]:
                continue
            k = key[y, x]
            o = k < 0
            for dy, dx in N4:
                n = _at(key, y + dy, x + dx, None)
                if n is None or n == k:
                    continue
                if n < 0 or depth is None or depth[y + dy, x + dx] > depth[y, x]:
                    o = True
            outer[y, x] = o
    return outer


def _removable(m, key, y, x):
    """Block (y, x) of line mask ``m`` is an L-corner the thinning may remove, and the side
    (index into N4) whose colour it then takes (-1: its own region is that side's)."""
    nb = [bool(_at(m, y + dy, x + dx, False)) for dy, dx in N4]
    if sum(nb) != 2 or not ((nb[0] or nb[1]) and (nb[2] or nb[3])):
        return False, -1
    h = 0 if nb[0] else 1
    v = 2 if nb[2] else 3
    a, b = 1 - h, 5 - v                  # the opposite sides: not line (two line neighbours)
    (ay, ax), (by, bx) = N4[a], N4[b]
    oy, ox = ay + by, ax + bx            # the outer diagonal: a line there would be cut off
    if _at(m, y + oy, x + ox, False):
        return False, -1
    ka, kb = _at(key, y + ay, x + ax, None), _at(key, y + by, x + bx, None)
    if ka is None or kb is None or ka != kb:   # a gap between two regions (or to the border)
        return False, -1
    return True, (-1 if ka == key[y, x] else a)


def thin(line, key, rounds: int = ROUNDS):
    """Pixel-perfect lines: ``rounds`` x the four subfields, each removing at once its
    removable L-corners (no two blocks of a subfield are 8-neighbours, so each removal keeps
    the line's 8-connectivity and the other regions' 4-connectivity). Returns (line, take):
    ``take`` = -1, or the N4 side whose colour a removed block takes (its own region was not
    the regions' it now joins)."""
    m = np.asarray(line, bool).copy()
    take = np.full(m.shape, -1, np.int64)
    H, W = m.shape
    for _ in range(rounds):
        for sx, sy in SUBFIELDS:
            cut = []
            for y in range(sy, H, 2):
                for x in range(sx, W, 2):
                    if m[y, x]:
                        ok, side = _removable(m, key, y, x)
                        if ok:
                            cut.append((y, x, side))
            for y, x, side in cut:
                m[y, x] = False
                take[y, x] = side
    return m, take


def object_keep(outline, key, outer, table) -> np.ndarray:
    """Per-object keys (docs/objects.md): a line block is kept where its object (its own, or on
    the background the largest id among its 4-neighbours) has its outline on, its edges on (for
    a block of the object itself) and its class on. ``table``: id -> ObjectParams."""
    H, W = key.shape
    keep = np.ones((H, W), bool)
    for y, x in zip(*np.nonzero(outline)):
        k = key[y, x]
        oid = k
        if k < 0:
            for dy, dx in N4:
                n = _at(key, y + dy, x + dx, None)
                if n is not None:
                    oid = max(oid, n)
        o = table.get(int(oid))
        if o is not None:
            keep[y, x] = o.outline and (k < 0 or o.edges) and \
                (o.outer_lines if outer[y, x] else o.inner_lines)
    return keep


def line_state(outline, key, art, depth=None, objects=None) -> dict:
    """The line stage: ``line`` (kept line blocks), ``outer`` (class), ``take`` (see
    ``thin``); ``objects``: {object id: ObjectParams} of objects with their own keys."""
    outline = np.asarray(outline, bool)
    key = np.asarray(key, np.int64)
    outer = classify(outline, key, depth)
    keep = np.where(outer, art.outer_lines, art.inner_lines)
    if objects:
        keep &= object_keep(outline, key, outer, objects)
    line = outline & keep
    take = np.full(line.shape, -1, np.int64)
    if art.pixel_perfect:
        line, take = thin(line, key)
    return {"line": line, "outer": outer & line, "take": take}
