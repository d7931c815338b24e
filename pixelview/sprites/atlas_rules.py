"""What may share a sprite atlas page and where its tiles go (pixelview/sprites/atlas.py; docs/sprites.md,
"Atlas batching"): the chain's reach around a covered pixel, the plans that are rendered one
frame at a time, the page grid, and the exact check of a frame's border ring."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..params import ChainParams
from ..chain.request import RenderRequest

#: the largest page edge (GL_MAX_TEXTURE_SIZE is at least 16384 on every driver we run)
MAX_EDGE = 8192


def reach(params: ChainParams, plan) -> int:
    """How far (in the lighting's output units: pixels, or blocks under block lighting) a
    covered pixel can change the post chain's output: the blur's radius, Sobel, NMS, the
    sub-pixel refinement and the outline scatter (2) on pixels, then the block a pixel lies in
    and the outline's width in blocks; on the block grid the same stages count in blocks.
    One more of each as margin."""
    P = params.pixelate.pixel_size
    rb = params.edge.blur_size // 2
    w = params.pixelate.outline_width
    if plan.block_edges:
        blocks = rb + 6 + w + 1
        return blocks if plan.pre_pixelated else blocks * P
    return rb + 6 + (w + 2) * P


def batch_refusal(params: ChainParams, plan, request: RenderRequest) -> str | None:
    """Why frames of ``params`` cannot share a page (None: they can). Stages that see the
    frame's camera or the whole frame after the lighting run on one frame only."""
    if plan.dither_anchor != "screen":
        return f"the '{plan.dither_anchor}' dither anchor reads the frame's camera"
    if plan.auto_palette:
        return "an 'auto' palette fitted per frame sees the whole frame"
    if request.keep or request.timing:
        return "a request that keeps extra stages or times passes"
    return None


@dataclass(frozen=True)
class Layout:
    """Tiles of ``tile`` (w, h) on a ``pitch`` grid, ``cols`` x ``rows`` a page."""

    tile: tuple
    pitch: tuple
    cols: int
    rows: int

    @property
    def per_page(self) -> int:
        return self.cols * self.rows

    @property
    def size(self) -> tuple:
        return (self.cols * self.pitch[0], self.rows * self.pitch[1])

    def origin(self, slot: int) -> tuple:
        return ((slot % self.cols) * self.pitch[0], (slot // self.cols) * self.pitch[1])


def layout(tile, align: int, frames: int, page_pixels: int, unit: int = 1) -> Layout | None:
    """The page grid for ``frames`` tiles of ``tile``, origins on multiples of ``align``; None
    when fewer than two tiles fit in ``page_pixels`` (one at a time is as fast). ``unit``:
    screen pixels per tile texel (PixelSize under block lighting): the page's screen size, the
    output size of its post chain, stays within ``MAX_EDGE`` on each side.

    One column while the page's edge allows: the edge stages shade per row of 16-pixel tiles
    the span from the first to the last covered one (passes/coverage.py), so tiles side by
    side would shade the gaps between their models; stacked, each row holds one frame and
    shades what the frame alone does."""
    pitch = tuple(-(-int(t) // align) * align for t in tile)
    fit = page_pixels // max(1, pitch[0] * pitch[1])
    n = min(frames, fit)
    if n < 2:
        return None
    edge = MAX_EDGE // max(1, int(unit))
    rows = max(1, min(n, edge // pitch[1]))
    cols = max(1, min(-(-n // rows), fit // rows, edge // pitch[0]))
    if cols * rows < 2:
        return None
    return Layout(tuple(int(t) for t in tile), pitch, cols, rows)


def near_border(color: np.ndarray, ring: int) -> bool:
    """Whether a covered pixel (alpha > 0) of ``color`` (H x W x 4 codes) lies within ``ring``
    of the border."""
    h, w = color.shape[:2]
    a = color[..., 3]
    if 2 * ring >= min(h, w):
        return bool(a.any())
    return bool(a[:ring].any() or a[h - ring:].any() or a[:, :ring].any()
                or a[:, w - ring:].any())
