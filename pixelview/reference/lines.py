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


#: (dy, dx) of the 8 neighbours in cyclic order (E, NE, N, NW, W, SW, S, SE; N = the previous
#: texel row): Yokoi's connectivity number reads them in this order; the GPU's RING is the same
RING = ((0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0), (1, 1))


def _shown(key, take, y, x):
    """The region block (y, x) shows: its own, or for a block the thinning removed into
    another region, that region (the block of its ``take`` side, whose own it is); None outside
    the grid."""
    H, W = key.shape
    if not (0 <= y < H and 0 <= x < W):
        return None
    t = take[y, x]
    if t >= 0:
        y, x = y + N4[t][0], x + N4[t][1]
    return int(key[y, x])


def _side_into(m, key, take, y, x, r, sides):
    """The side whose block a block removed into region ``r`` shows: -1 where ``r`` is its own
    region, else the first of ``sides`` whose block is no line, of region ``r`` and shows its own
    colour (so that the composite, which reads one neighbour's colour, shows ``r``); None where
    there is none."""
    if r == key[y, x]:
        return -1
    for s in sides:
        yy, xx = y + N4[s][0], x + N4[s][1]
        if not m[yy, xx] and key[yy, xx] == r and take[yy, xx] < 0:
            return s
    return None


def _corner(m, key, take, y, x, nb):
    """The L-corner rule: an L-corner (exactly two line 4-neighbours, one horizontal, one
    vertical) whose outer diagonal is no line block and whose two other 4-neighbours show one
    region. Returns the side it takes (``_side_into``) or None."""
    h = 0 if nb[0] else 1
    v = 2 if nb[2] else 3
    a, b = 1 - h, 5 - v                  # the opposite sides: not line (two line neighbours)
    (ay, ax), (by, bx) = N4[a], N4[b]
    oy, ox = ay + by, ax + bx            # the outer diagonal: a line there would be cut off
    if _at(m, y + oy, x + ox, False):
        return None
    ka, kb = _shown(key, take, y + ay, x + ax), _shown(key, take, y + by, x + bx)
    if ka is None or kb is None or ka != kb:   # a gap between two regions (or to the border)
        return None
    return _side_into(m, key, take, y, x, ka, (a, b))


def simple_into(m, key, take, y, x):
    """The region a line block (y, x) may join without changing the topology, or None: all its
    non-line 4-neighbours exist and show one region R (``_shown``), it has at least two line
    8-neighbours (not the end of a line), and Yokoi's 8-connectivity number is 1 with "non-line
    and showing R" as the background: the sum over the 4-neighbours k (ring order E, NE, N, ...)
    of xb_k - xb_k xb_k+1 xb_k+2. Then the line's 8-connected components and R's 4-connected
    ones are those without the block, and no other region gains a neighbour."""
    keys = set()
    for dy, dx in N4:
        if not (0 <= y + dy < m.shape[0] and 0 <= x + dx < m.shape[1]):
            return None                  # at the grid's border: no region to join
        if not m[y + dy, x + dx]:
            keys.add(_shown(key, take, y + dy, x + dx))
    if len(keys) != 1:
        return None                      # interior (no open side) or two regions beside it
    r = keys.pop()
    xb = [not _at(m, y + dy, x + dx, True) and _shown(key, take, y + dy, x + dx) == r
          for dy, dx in RING]
    lines8 = sum(bool(_at(m, y + dy, x + dx, False)) for dy, dx in RING)
    yokoi = sum(xb[k] and not (xb[k + 1] and xb[(k + 2) % 8]) for k in (0, 2, 4, 6))
    return r if yokoi == 1 and lines8 >= 2 else None


def _two_wide(m, outer, y, x, nb):
    """A block of a run exactly two line blocks across (horizontally or vertically: the block
    on one side is line, the blocks beyond it and on the other side are not), the other block
    of the same class, or outer where this one is inner (an inner line touching a silhouette
    line gives way)."""
    for q in range(4):
        dy, dx = N4[q]
        if not nb[q] or nb[q ^ 1] or _at(m, y + 2 * dy, x + 2 * dx, False):
            continue
        if outer is None or outer[y + dy, x + dx] or not outer[y, x]:
            return True
    return False


def _removable(m, key, take, y, x, outer=None, two_wide=False):
    """The side (index into N4) whose colour block (y, x) of line mask ``m`` takes when the
    thinning removes it (-1: its own region's), or None where it stays. Two rules: the
    L-corner rule (``_corner``), and with ``two_wide`` a block of a two-wide run (``_two_wide``)
    that is a simple point (``simple_into``)."""
    nb = [bool(_at(m, y + dy, x + dx, False)) for dy, dx in N4]
    if sum(nb) == 2 and (nb[0] or nb[1]) and (nb[2] or nb[3]):
        side = _corner(m, key, take, y, x, nb)
        if side is not None:
            return side
    if not two_wide or not _two_wide(m, outer, y, x, nb):
        return None
    r = simple_into(m, key, take, y, x)
    if r is None:
        return None
    return _side_into(m, key, take, y, x, r, [s for s in range(4) if not nb[s]])


def thin(line, key, rounds: int = ROUNDS, outer=None, two_wide: bool = False):
    """Pixel-perfect lines: ``rounds`` x the four subfields, each removing at once its
    removable blocks (``_removable``; no two blocks of a subfield are 8-neighbours, so each
    removal keeps the line's 8-connectivity and the other regions' 4-connectivity). ``outer``:
    the class of each block (the two-wide rule's); ``two_wide``: that rule on. Returns (line,
    take): ``take`` = -1, or the N4 side whose colour a removed block takes (its own region was
    not the region it now joins; that side's block shows its own)."""
    m = np.asarray(line, bool).copy()
    key = np.asarray(key, np.int64)
    take = np.full(m.shape, -1, np.int64)
    H, W = m.shape
    for _ in range(rounds):
        for sx, sy in SUBFIELDS:
            cut = []
            for y in range(sy, H, 2):
                for x in range(sx, W, 2):
                    if m[y, x]:
                        side = _removable(m, key, take, y, x, outer, two_wide)
                        if side is not None:
                            cut.append((y, x, side))
            for y, x, side in cut:
                m[y, x] = False
                take[y, x] = side
    return m, take


def line_object(key, y, x) -> int:
    """The object of line block (y, x), as the line stage keeps it: its own id, or on the
    background (-1) the largest id among its 4-neighbours."""
    H, W = key.shape
    oid = int(key[y, x])
    if oid < 0:
        for dy, dx in N4:
            if 0 <= y + dy < H and 0 <= x + dx < W:
                oid = max(oid, int(key[y + dy, x + dx]))
    return oid


def object_keep(outline, key, outer, table) -> np.ndarray:
    """Per-object keys (docs/objects.md): a line block is kept where its object (its own, or on
    the background the largest id among its 4-neighbours) has its outline on, its edges on (for
    a block of the object itself) and its class on. ``table``: id -> ObjectParams."""
    H, W = key.shape
    keep = np.ones((H, W), bool)
    for y, x in zip(*np.nonzero(outline)):
        k = key[y, x]
        o = table.get(line_object(key, y, x))
        if o is not None:
            keep[y, x] = o.outline and (k < 0 or o.edges) and \
                (o.outer_lines if outer[y, x] else o.inner_lines)
    return keep


def line_state(outline, key, art, depth=None, objects=None, outline_width: int = 1) -> dict:
    """The line stage: ``line`` (kept line blocks), ``outer`` (class), ``take`` (see
    ``thin``); ``objects``: {object id: ObjectParams} of objects with their own keys;
    ``outline_width``: the two-wide rule runs only at width 1 (a wider line was asked for)."""
    outline = np.asarray(outline, bool)
    key = np.asarray(key, np.int64)
    outer = classify(outline, key, depth)
    keep = np.where(outer, art.outer_lines, art.inner_lines)
    if objects:
        keep &= object_keep(outline, key, outer, objects)
    line = outline & keep
    take = np.full(line.shape, -1, np.int64)
    if art.pixel_perfect:
        line, take = thin(line, key, outer=outer, two_wide=outline_width <= 1)
    return {"line": line, "outer": outer & line, "take": take}
