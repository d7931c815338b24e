"""The reference steps of issue 20's stages (docs/lines.md) inside ``reference.chain``: the
line stage, the hue shift, the flat fill and the line composite, on the chain's ``_Frame``
(its ``out`` dict). The colours the dither reads after them are ``out['fill']`` (the
pixelation's own stay ``out['pixelated']``, as the GPU frame keeps them)."""

from __future__ import annotations

import numpy as np

from ..palettes import load_palette
from ..chain.steps import FillsStep, LinesStep
from .dither import dither
from .fills import composite_blocks, flat_fill, hue_shift
from .lines import line_state
from .pixelate import block_grid


def colors(f) -> np.ndarray:
    """The block colours the next step reads: after a hue shift or a flat fill, theirs."""
    return f.out.get("fill", f.out["pixelated"])


def _centre_coverage(f) -> np.ndarray:
    W, H = f.size
    g = block_grid(W, H, f.params.pixelate.pixel_size)
    if f.coverage is None:
        return np.ones((g.nby, g.nbx), bool)
    return np.asarray(f.coverage, bool)[g.cy[:, None], g.cx[None, :]]


def region_key(f):
    """(key, depth) of the blocks: the object id at the block centre (-1 = none), or, without
    ids, 0 where the centre is covered; the centre's linear depth (None without geometry)."""
    W, H = f.size
    g = block_grid(W, H, f.params.pixelate.pixel_size)
    geo = f.geometry
    if geo is not None and geo.get("ids") is not None:
        sel = (g.cy[:, None], g.cx[None, :])
        ids = np.asarray(geo["ids"])[sel]
        key = np.where(ids > 0, np.floor(ids + 0.5), -1).astype(np.int64)
        return key, np.asarray(geo["depth"], np.float64)[sel]
    return np.where(_centre_coverage(f), 0, -1).astype(np.int64), None


def lines_step(step: LinesStep, f) -> None:
    key, depth = region_key(f)
    g_shape = key.shape
    outline = f.out.get("outline", np.zeros(g_shape, bool))
    art = f.params.art if step.perfect == f.params.art.pixel_perfect else \
        f.params.art.replace(pixel_perfect=step.perfect)
    f.out["key"] = key
    f.out["lines"] = line_state(outline, key, art, depth,
                                outline_width=f.params.pixelate.outline_width)
    if step.hue:            # the GPU's first line pass makes the shift (steps.LinesStep)
        _shift(f)


def _shift(f) -> None:
    """The hue shift of the covered blocks: the colours every later step reads."""
    x = colors(f)
    bg = ~_centre_coverage(f)
    f.out["fill"] = np.where(bg[..., None], x, hue_shift(x, f.params.art))


def fills_step(step: FillsStep, f) -> None:
    """The hue shift of the covered blocks (where the line stage did not make it), then the
    flat fill on the plain quantisation's indices of the (shifted) colours."""
    if step.hue:
        _shift(f)
    x = colors(f)
    if step.flat:
        index = dither(x, f.params.dither.replace(mode="none"))
        x = flat_fill(x, index, f.out["lines"]["line"], f.out["key"], step.flat)
    f.out["fill"] = x


def line_blocks(f) -> np.ndarray:
    """The composite's blocks (nby x nbx x 4 RGBA) with the line stage's lines
    (reference/fills.py composite_blocks); alpha 1 unless ``output.transparent``."""
    p = f.params
    dp = p.dither
    pal = np.asarray(load_palette(dp.palette), np.float64) \
        if dp.palette and dp.palette != "auto" else None
    cov = _centre_coverage(f).astype(np.float64)
    D = np.concatenate([f.out["dithered"], cov[..., None]], axis=-1)
    blocks = composite_blocks(D, f.out["lines"], f.out["key"], p.art, p.pixelate.outline_color,
                              pal, dp.levels)
    out = np.ones(blocks.shape[:2] + (4,), dtype=np.float64)
    out[..., :3] = blocks[..., :3]
    if p.output.transparent:
        out[..., 3] = blocks[..., 3]
    return out


STEPS = {LinesStep: lines_step, FillsStep: fills_step}
