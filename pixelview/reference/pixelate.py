"""Stage 8 of ``docs/algorithm.md`` in float64: the block grid, block colours (``center``,
``average`` in linear light, ``edge_aware``) and the outline mask on the block grid.

Block ``(bx, by)`` covers ``x in [bx P, min((bx + 1) P, W))``, ``y`` likewise; block arrays are
indexed ``[by, bx]`` (nby x nbx [x 3]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..params import PixelateParams
from .color import srgb_decode, srgb_encode


@dataclass(frozen=True)
class BlockGrid:
    """``nbx x nby = ceil(W/P) x ceil(H/P)`` blocks anchored at the top-left pixel.

    ``x0``/``x1`` (nbx,) are the first and one-past-last column of each block column, ``cx`` the
    centre column ``min(bx P + P // 2, W - 1)``; ``y0``, ``y1``, ``cy`` likewise for rows;
    ``bx_of_x`` (W,) and ``by_of_y`` (H,) map pixels to their block."""

    W: int
    H: int
    P: int
    nbx: int
    nby: int
    x0: np.ndarray
    x1: np.ndarray
    y0: np.ndarray
    y1: np.ndarray
    cx: np.ndarray
    cy: np.ndarray
    bx_of_x: np.ndarray
    by_of_y: np.ndarray


def block_grid(W: int, H: int, P: int) -> BlockGrid:
    """The block grid of a ``W x H`` image with blocks of ``P`` pixels (stage 8)."""
    if W < 1 or H < 1 or P < 1:
        raise ValueError(f"block_grid needs W, H, P >= 1, not {W}, {H}, {P}")
    nbx, nby = -(-W // P), -(-H // P)
    bx, by = np.arange(nbx), np.arange(nby)
    return BlockGrid(W, H, P, nbx, nby,
                     bx * P, np.minimum((bx + 1) * P, W), by * P, np.minimum((by + 1) * P, H),
                     np.minimum(bx * P + P // 2, W - 1), np.minimum(by * P + P // 2, H - 1),
                     np.arange(W) // P, np.arange(H) // P)


def _block_sums(a: np.ndarray, g: BlockGrid) -> np.ndarray:
    """Per-block sums of an H x W [x C] array."""
    s = np.add.reduceat(a, g.y0, axis=0)
    return np.add.reduceat(s, g.x0, axis=1)


def _center(C: np.ndarray, g: BlockGrid) -> np.ndarray:
    return C[g.cy[:, None], g.cx[None, :]]


def _average(C: np.ndarray, g: BlockGrid) -> np.ndarray:
    lin = srgb_decode(C)
    counts = np.outer(g.y1 - g.y0, g.x1 - g.x0).astype(np.float64)
    return srgb_encode(_block_sums(lin, g) / counts[..., None])


def _edge_aware(C: np.ndarray, edges: np.ndarray, g: BlockGrid) -> np.ndarray:
    H, W = edges.shape
    free = ~edges
    # Components of the non-edge pixels, 4-connected, never across a block border: label an
    # array with a one-pixel gap between blocks.
    ix = np.arange(W) + g.bx_of_x
    iy = np.arange(H) + g.by_of_y
    gapped = np.zeros((H + g.nby - 1, W + g.nbx - 1), dtype=bool)
    gapped[iy[:, None], ix[None, :]] = free
    labels, count = ndimage.label(gapped)
    L = labels[iy[:, None], ix[None, :]]                      # 0 on edge pixels
    lin = srgb_decode(C)
    counts = np.bincount(L.ravel(), minlength=count + 1).astype(np.float64)
    sums = np.stack([np.bincount(L.ravel(), weights=lin[..., k].ravel(), minlength=count + 1)
                     for k in range(3)], axis=-1)
    seed = L[g.cy[:, None], g.cx[None, :]].copy()            # nby x nbx
    # Centre on an edge: the nearest non-edge pixel of the block (squared Euclidean distance,
    # row-major first among equals) is the seed.
    for by, bx in zip(*np.nonzero(seed == 0)):
        y0, y1, x0, x1 = g.y0[by], g.y1[by], g.x0[bx], g.x1[bx]
        sub = free[y0:y1, x0:x1]
        if not sub.any():
            continue                                          # all edge: centre sample
        yy, xx = np.mgrid[y0:y1, x0:x1]
        d2 = (yy - g.cy[by]) ** 2 + (xx - g.cx[bx]) ** 2
        d2 = np.where(sub, d2, np.iinfo(np.int64).max)
        k = int(np.argmin(d2))                                # first minimum, row-major
        seed[by, bx] = L[y0 + k // (x1 - x0), x0 + k % (x1 - x0)]
    out = _center(C, g).copy()
    has = seed > 0
    out[has] = srgb_encode(sums[seed[has]] / counts[seed[has]][:, None])
    return out


def block_colors(C, edges, params: PixelateParams, mode: str | None = None) -> np.ndarray:
    """Block colours (nby x nbx x 3, sRGB 0..1) of an H x W x 3 sRGB image (stage 8).

    ``center``: ``C`` at the block's centre pixel. ``average``: the block mean in linear light
    (decode, mean, encode). ``edge_aware``: the linear-light mean of the block's pixels
    4-connected to the centre through non-edge pixels of the block; a centre on an edge uses
    the nearest non-edge pixel of the block as the seed; an all-edge block takes the centre
    sample. ``edges`` (H x W bool) is only read by ``edge_aware`` (None = no edges).
    ``mode``: the rule that runs (a plan's ``PixelateStep.mode``; None: ``params.mode``)."""
    C = np.asarray(C, dtype=np.float64)
    H, W = C.shape[:2]
    g = block_grid(W, H, params.pixel_size)
    mode = params.mode if mode is None else mode
    if mode == "center":
        return _center(C, g).copy()
    if mode == "average":
        return _average(C, g)
    e = np.zeros((H, W), dtype=bool) if edges is None else np.asarray(edges, dtype=bool)
    return _edge_aware(C, e, g)


def outline_mask(edges, subpixel, P: int, W: int, H: int, width: int) -> np.ndarray:
    """Outline blocks (nby x nbx bool): block ``(bx, by)`` holds the refined point
    ``(x + dx, y + dy)`` of an edge pixel, ``bx = floor((x + dx + 0.5) / P)`` (clamped to the
    grid), ``by`` likewise; ``width > 1`` dilates the mask by ``width - 1`` blocks
    (8-neighbourhood). ``subpixel`` is H x W x 2 ``(dx, dy)`` or None (zero offsets)."""
    g = block_grid(W, H, P)
    e = np.asarray(edges, dtype=bool)
    ys, xs = np.nonzero(e)
    if subpixel is None:
        dx = dy = np.zeros(len(xs))
    else:
        sp = np.asarray(subpixel, dtype=np.float64)
        dx, dy = sp[ys, xs, 0], sp[ys, xs, 1]
    bx = np.clip(np.floor((xs + dx + 0.5) / P).astype(np.int64), 0, g.nbx - 1)
    by = np.clip(np.floor((ys + dy + 0.5) / P).astype(np.int64), 0, g.nby - 1)
    mask = np.zeros((g.nby, g.nbx), dtype=bool)
    mask[by, bx] = True
    if width > 1 and mask.any():
        r = width - 1
        mask = ndimage.binary_dilation(mask, structure=np.ones((2 * r + 1, 2 * r + 1), bool))
    return mask


def expand_blocks(block_values: np.ndarray, W: int, H: int, P: int) -> np.ndarray:
    """Full-resolution H x W [x C] image whose pixel ``(x, y)`` takes block
    ``(x // P, y // P)``'s value."""
    g = block_grid(W, H, P)
    return block_values[g.by_of_y[:, None], g.bx_of_x[None, :]]
