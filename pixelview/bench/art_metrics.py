"""What a pixel artist judges first, measured on sprite images (issue 20; docs/lines.md): pure
numpy on an RGBA sprite (one pixel = one block) and, where the chain drew lines, its line mask.

- **orphans**: opaque pixels none of whose 4 neighbours is opaque with the same RGB (a speck;
  pixel-art lint tools fail a sprite past about 15 of them); **fill orphans**: those that are
  not line pixels, of the opaque pixels that are not (a one-pixel diagonal line is made of
  4-neighbour orphans by construction: its pixels touch only diagonally);
- **orphans off diagonal lines** (a second column beside the first, not a new definition):
  the orphans that are not *diagonal line pixels*, line pixels with no line 4-neighbour and at
  least one line 8-neighbour. Such a pixel is a 4-neighbour orphan unless it has a fill
  colour, so the 4-neighbour count and a one-pixel 45-degree line conflict; the rest is what
  the chain can still remove;
- **L-corners**: line pixels with a line neighbour both horizontally and vertically (the line
  is locally two pixels thick; Aseprite's "pixel perfect" stroke removes them);
- **one-pixel share**: line pixels whose shorter run (horizontal or vertical, along line
  pixels) is 1 pixel;
- **silhouette closure**: share of the silhouette boundary pixels (opaque pixels with a
  transparent or outside 4-neighbour) that are line pixels;
- **distinct colours** of the opaque pixels.

``lines_8_components`` and ``background_4_components`` are the topology the line stage keeps
(tests/test_lines.py).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

_SHIFTS = ((0, 1), (0, -1), (1, 0), (-1, 0))     # (dy, dx): right, left, down, up


def _neighbour(a: np.ndarray, dy: int, dx: int, fill) -> np.ndarray:
    """``a`` shifted so that element (y, x) holds a[y + dy, x + dx] (``fill`` outside)."""
    out = np.full_like(a, fill)
    H, W = a.shape[:2]
    ys, yd = (slice(dy, H), slice(0, H - dy)) if dy >= 0 else (slice(0, H + dy), slice(-dy, H))
    xs, xd = (slice(dx, W), slice(0, W - dx)) if dx >= 0 else (slice(0, W + dx), slice(-dx, W))
    out[yd, xd] = a[ys, xs]
    return out


def opaque_of(rgba: np.ndarray) -> np.ndarray:
    rgba = np.asarray(rgba)
    return rgba[..., 3] > 0 if rgba.shape[-1] == 4 else np.ones(rgba.shape[:2], bool)


def orphans(rgba: np.ndarray) -> np.ndarray:
    """H x W bool: opaque pixels with no opaque 4-neighbour of the same RGB."""
    rgba = np.asarray(rgba)
    op = opaque_of(rgba)
    key = (rgba[..., 0].astype(np.int64) << 16) | (rgba[..., 1].astype(np.int64) << 8) \
        | rgba[..., 2].astype(np.int64)
    key = np.where(op, key, -1)
    same = np.zeros(op.shape, bool)
    for dy, dx in _SHIFTS:
        same |= _neighbour(key, dy, dx, -2) == key
    return op & ~same


def _count4(m: np.ndarray) -> np.ndarray:
    return sum(_neighbour(m, dy, dx, False).astype(np.int64) for dy, dx in _SHIFTS)


def diagonal_line(lines: np.ndarray) -> np.ndarray:
    """H x W bool: line pixels with no line 4-neighbour and a line diagonal neighbour (the
    pixels of a one-pixel diagonal line: they touch the line only diagonally)."""
    m = np.asarray(lines, bool)
    diag = sum(_neighbour(m, dy, dx, False).astype(np.int64)
               for dy, dx in ((1, 1), (1, -1), (-1, 1), (-1, -1)))
    return m & (_count4(m) == 0) & (diag > 0)


def l_corners(lines: np.ndarray) -> np.ndarray:
    """H x W bool: line pixels with a line 4-neighbour horizontally and one vertically."""
    m = np.asarray(lines, bool)
    h = _neighbour(m, 0, 1, False) | _neighbour(m, 0, -1, False)
    v = _neighbour(m, 1, 0, False) | _neighbour(m, -1, 0, False)
    return m & h & v


def _runs(m: np.ndarray) -> np.ndarray:
    """Length of the horizontal run of True each True element of ``m`` lies in (0 elsewhere)."""
    out = np.zeros(m.shape, np.int64)
    for y in range(m.shape[0]):
        row = np.concatenate(([False], m[y], [False])).astype(np.int8)
        d = np.diff(row)
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        for s, e in zip(starts, ends):
            out[y, s:e] = e - s
    return out


def one_pixel(lines: np.ndarray) -> np.ndarray:
    """H x W bool: line pixels whose shorter run across the line (horizontal or vertical) is 1."""
    m = np.asarray(lines, bool)
    return m & (np.minimum(_runs(m), _runs(m.T).T) == 1)


def silhouette(rgba: np.ndarray) -> np.ndarray:
    """H x W bool: opaque pixels with a transparent (or outside) 4-neighbour."""
    op = opaque_of(rgba)
    edge = np.zeros(op.shape, bool)
    for dy, dx in _SHIFTS:
        edge |= ~_neighbour(op, dy, dx, False)
    return op & edge


def distinct_colors(rgba: np.ndarray) -> int:
    rgba = np.asarray(rgba)
    rgb = rgba[..., :3][opaque_of(rgba)]
    return int(len(np.unique(rgb.reshape(-1, 3), axis=0))) if len(rgb) else 0


def lines_8_components(lines: np.ndarray) -> int:
    """8-connected components of the line pixels."""
    return int(ndimage.label(np.asarray(lines, bool), structure=np.ones((3, 3), bool))[1])


def background_4_components(lines: np.ndarray) -> int:
    """4-connected components of the pixels that are not line pixels."""
    return int(ndimage.label(~np.asarray(lines, bool))[1])


def sprite_metrics(rgba: np.ndarray, lines: np.ndarray | None = None) -> dict:
    """The counts of one sprite (``lines``: its line mask, H x W bool, or None)."""
    op = opaque_of(rgba)
    sil = silhouette(rgba)
    out = {"opaque": int(op.sum()), "orphans": int(orphans(rgba).sum()),
           "colors": distinct_colors(rgba), "silhouette": int(sil.sum())}
    if lines is not None:
        m = np.asarray(lines, bool) & op
        orph = orphans(rgba)
        out.update(line=int(m.sum()), l_corners=int(l_corners(m).sum()),
                   fill_orphans=int((orph & ~m).sum()),
                   diagonal_orphans=int((orph & diagonal_line(m)).sum()),
                   one_pixel=int(one_pixel(m).sum()), closed=int((sil & m).sum()))
    return out


def summary(rows: list[dict]) -> dict:
    """Shares over many sprites' ``sprite_metrics``: orphans % of opaque pixels and per frame,
    (with lines) fill orphans % of the fill pixels, orphans off diagonal lines % of the opaque
    pixels and the diagonal line pixels' share of the orphans, L-corner % and one-pixel % of
    line pixels, silhouette closure %, distinct colours (max)."""
    def tot(k):
        return sum(r.get(k, 0) for r in rows)

    def pct(a, b):
        return 100.0 * a / b if b else 0.0

    n = max(len(rows), 1)
    out = {"frames": len(rows), "orphans_pct": pct(tot("orphans"), tot("opaque")),
           "orphans_per_frame": tot("orphans") / n,
           "orphans_max_frame": max((r["orphans"] for r in rows), default=0),
           "colors_max": max((r["colors"] for r in rows), default=0)}
    if rows and "line" in rows[0]:
        out.update(fill_orphans_pct=pct(tot("fill_orphans"), tot("opaque") - tot("line")),
                   off_diagonal_pct=pct(tot("orphans") - tot("diagonal_orphans"),
                                        tot("opaque")),
                   diagonal_share_pct=pct(tot("diagonal_orphans"), tot("orphans")),
                   l_corner_pct=pct(tot("l_corners"), tot("line")),
                   one_pixel_pct=pct(tot("one_pixel"), tot("line")),
                   closure_pct=pct(tot("closed"), tot("silhouette")))
    return out
