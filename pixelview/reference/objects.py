"""Per-object settings (docs/objects.md) in float64 / numpy, independent of the GPU code.

``settings`` below is a list of :class:`~pixelview.params_objects.ObjectParams` for object ids 1..n
(id 0, the background, is always 'as the chain'); ``ids`` is the G-buffer's object id per pixel
(H x W, y-down, as ``Frame.read('ids')``).

- lighting: ``pixel_bands(ids, settings)`` is the per-pixel band count handed to
  ``reference.lighting.shade(bands=)``: -1 = the chain's toon setting, 0 = off, n = n bands with
  the edges ``k / n``;
- dither: blocks of an object with ``dither`` off take the plain quantisation
  (``dither_with_objects``);
- outlines: ``composite_blocks`` keeps an outline block when its object's ``outline`` is on and,
  for a block of the object itself, its ``edges`` are on; the object of a background block is
  the largest id among its 8 neighbours' centre samples; a (dilated) outline block takes the
  colour of the largest kept object id in its window, or ``pixelate.outline_color``.
"""

from __future__ import annotations

import numpy as np

from ..params import ChainParams
from ..params_objects import ObjectParams
from .dither import dither
from .pixelate import block_grid


def _lookup(ids, settings, attr, background):
    vals = np.array([background] + [getattr(s, attr) for s in settings], dtype=object)
    i = np.asarray(np.rint(ids), dtype=np.int64)
    i = np.where((i > 0) & (i <= len(settings)), i, 0)
    return vals[i]


def pixel_bands(ids, settings: list[ObjectParams]) -> np.ndarray:
    return _lookup(ids, settings, "toon_bands", -1).astype(np.int64)


def block_ids(ids, W: int, H: int, P: int, block_res: bool = False) -> np.ndarray:
    """The object id of each block: its centre pixel's (nby x nbx); ``block_res``: ``ids`` is
    already the block G-buffer."""
    i = np.asarray(np.rint(ids), dtype=np.int64)
    if block_res:
        return i
    g = block_grid(W, H, P)
    return i[g.cy[:, None], g.cx[None, :]]


def _dither_one(block_C, dp, off, palette=None):
    d = dither(block_C, dp, palette=palette)
    if off.any():
        plain = dither(block_C, dp.replace(mode="none"), palette=palette)
        d = np.where(off[..., None], plain, d)
    return d


def dither_with_objects(block_C, params: ChainParams, bids, settings, palette=None):
    """Stage 9 with the blocks of dither-off objects quantised plainly (mode 'none') and the
    blocks of an object with its own palette dithered with that palette."""
    off = _lookup(bids, settings, "dither", True).astype(bool) == False  # noqa: E712
    d = _dither_one(block_C, params.dither, off, palette)
    pals = _lookup(bids, settings, "palette", "")
    for spec in sorted({s.palette for s in settings} - {"", params.dither.palette}):
        mine = pals == spec
        if mine.any():
            d = np.where(mine[..., None],
                         _dither_one(block_C, params.dither.replace(palette=spec), off), d)
    return d


def _neighbour_max(bids):
    p = np.pad(bids, 1)
    nby, nbx = bids.shape
    m = np.zeros_like(bids)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            m = np.maximum(m, p[1 + dy:1 + dy + nby, 1 + dx:1 + dx + nbx])
    return m


def kept_outline(outline, bids, settings):
    """(kept mask, owner id) of the outline blocks before dilation."""
    n = len(settings)
    b = np.where((bids > 0) & (bids <= n), bids, 0)
    own = b > 0
    owner = np.where(own, b, _neighbour_max(b))
    on = _lookup(owner, settings, "outline", True).astype(bool)
    edges = _lookup(owner, settings, "edges", True).astype(bool)
    keep = np.asarray(outline, bool) & on & (~own | edges)
    return keep, np.where(keep, owner, 0)


def composite_blocks(dithered, outline, bids, settings, params: ChainParams):
    """Stage 10 on the block grid (nby x nbx x 3 sRGB): outline blocks per object."""
    keep, owner = kept_outline(outline, bids, settings)
    R = params.pixelate.outline_width - 1
    nby, nbx = keep.shape
    pk = np.pad(keep, R)
    po = np.pad(owner, R)
    hit = np.zeros_like(keep)
    best = np.zeros_like(owner)
    for dy in range(-R, R + 1):
        for dx in range(-R, R + 1):
            k = pk[R + dy:R + dy + nby, R + dx:R + dx + nbx]
            o = po[R + dy:R + dy + nby, R + dx:R + dx + nbx]
            hit |= k
            best = np.where(k, np.maximum(best, o), best)
    colors = np.array([params.pixelate.outline_color] +
                      [s.outline_color or params.pixelate.outline_color for s in settings],
                      dtype=np.float64)
    oc = colors[np.clip(best, 0, len(settings))]
    return np.where(hit[..., None], oc, np.asarray(dithered, np.float64))
