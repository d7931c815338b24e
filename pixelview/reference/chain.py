"""The post chain of ``docs/algorithm.md`` (stages 2-10) in float64, every stage returned.

``post_chain(C, params)`` takes the display image ``C`` (H x W x 3 sRGB 0..1, background already
filled in) and returns the dict of stages: full-resolution ``gray, blur, gx, gy, magnitude, nms,
edges, subpixel`` (H x W [x 2]); block-grid ``pixelated, dithered, outline`` (nby x nbx [x 3]);
and ``final`` (H x W x 4 float RGBA, sRGB).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..params import ChainParams
from ..plan import ChainPlan, chain_plan
from .dither import dither
from .fills import composite_blocks, flat_fill, hue_shift
from .lines import line_state
from .edges import canny, geometry_edges, grayscale
from .pixelate import block_colors, block_grid, expand_blocks, outline_mask


def _geometry(geometry, params):
    if geometry is None:
        raise ValueError(f"edge.source={params.edge.source!r} needs geometry=dict(depth=, "
                         "normal=, ids=)")
    return geometry_edges(geometry["depth"], geometry["normal"], geometry.get("ids"),
                          params.edge)


def _final(dithered, outline, params, coverage, W, H):
    g = block_grid(W, H, params.pixelate.pixel_size)
    oc = np.asarray(params.pixelate.outline_color, dtype=np.float64)
    blocks = np.where(outline[..., None], oc, dithered)
    out = np.ones((H, W, 4), dtype=np.float64)
    out[..., :3] = expand_blocks(blocks, W, H, g.P)
    if params.output.transparent and coverage is not None:
        cov = np.asarray(coverage, dtype=np.float64)
        alpha = np.maximum(cov[g.cy[:, None], g.cx[None, :]], outline.astype(np.float64))
        out[..., 3] = expand_blocks(alpha, W, H, g.P)
    return out


def block_coverage(coverage, W, H, P):
    """Coverage of each block's centre pixel (nby x nbx bool); all True without coverage."""
    g = block_grid(W, H, P)
    if coverage is None:
        return np.ones((g.nby, g.nbx), dtype=bool)
    return np.asarray(coverage, dtype=bool)[g.cy[:, None], g.cx[None, :]]


def post_chain(C, params: ChainParams, coverage=None, geometry=None,
               plan: ChainPlan | None = None) -> dict:
    """Run stages 2-10 of ``plan`` on the display image ``C``.

    ``plan`` (pixelview/plan.py) is what the GPU ran (``Frame.plan``) or, by default, the plan
    of ``params`` for a rendered model (``chain_plan(params, 'gbuffer')``): the reference stands
    for the chain after a G-buffer, whose ``geometry`` a caller may give or leave out.

    ``coverage`` (H x W bool, None = all covered): blocks whose centre pixel is background are
    not dithered (they keep their colour's code), and with ``output.transparent`` it gives the
    alpha of ``final`` (outline blocks are opaque);
    ``geometry = dict(depth=, normal=, ids=)`` (the G-buffer) is needed for ``edge.source``
    'geometry' and 'both'. The Canny stages are always computed from the image; ``edges`` and
    ``subpixel`` are those of ``edge.source`` (geometry edges have offset 0; 'both' is the union,
    a Canny pixel keeping its offset; 'none' has no edges and no outlines).

    Fast paths: ``edge.resolution = 'block'`` (or ``lighting.resolution = 'block'``, which implies
    it and ``center`` block colours) pixelates first, without edges (so ``edge_aware`` = average),
    then runs Canny on the block image: the Canny stages, ``edges`` and ``subpixel`` are then
    nby x nbx, each edge block (and each block holding a geometry edge pixel) is an outline block.
    """
    C = np.asarray(C, dtype=np.float64)
    H, W = C.shape[:2]
    plan = plan if plan is not None else chain_plan(params, "gbuffer")
    pp = params.pixelate
    src = plan.edge_source
    if pp.mode != plan.pixelate_mode:           # block lighting: centre samples
        pp = pp.replace(mode=plan.pixelate_mode)
    out: dict = {}

    if plan.block_edges:
        pixelated = block_colors(C, None, pp)
        gray = grayscale(pixelated)
        st = canny(gray, params.edge)
        out.update(gray=gray, **st)
        nby, nbx = gray.shape
        edges = np.zeros((nby, nbx), dtype=bool)
        if plan.canny:
            edges |= st["edges"]
        if src in ("geometry", "both"):      # each block holding a geometry edge pixel
            ge = _geometry(geometry, params)
            edges |= outline_mask(ge, None, pp.pixel_size, W, H, 1)
        out["edges"] = edges
        out["subpixel"] = np.zeros((nby, nbx, 2))
        outline = edges.copy() if plan.outline else np.zeros_like(edges)
        if pp.outline_width > 1 and outline.any():
            r = pp.outline_width - 1
            outline = ndimage.binary_dilation(outline, structure=np.ones((2 * r + 1,) * 2, bool))
    else:
        gray = grayscale(C)
        st = canny(gray, params.edge)
        out.update(gray=gray, **st)
        edges = np.zeros((H, W), dtype=bool)
        sp = np.zeros((H, W, 2))
        ge = None
        if plan.canny:
            edges |= st["edges"]
            sp = st["subpixel"]
        if plan.geometry_edges is not None:
            ge = _geometry(geometry, params)
            edges |= ge
        out["edges"] = edges
        out["subpixel"] = sp
        pixelated = block_colors(C, edges, pp)
        g = block_grid(W, H, pp.pixel_size)
        outline = np.zeros((g.nby, g.nbx), dtype=bool)
        if plan.outline_image:
            outline |= outline_mask(st["edges"], sp, pp.pixel_size, W, H, pp.outline_width)
        if plan.outline_geometry and ge is not None:
            outline |= outline_mask(ge, None, pp.pixel_size, W, H, pp.outline_width)

    bg = ~block_coverage(coverage, W, H, pp.pixel_size)
    art = _art_stages(plan, params, pixelated, outline, bg, geometry, W, H)
    out.update(art)
    pixelated = art.get("flat_fill", art.get("hue_shift", pixelated))
    dithered = dither(pixelated, params.dither)
    # background blocks (centre not covered) keep their colour: no pattern over empty space
    codes = np.floor(np.clip(pixelated, 0.0, 1.0) * 255.0 + 0.5) / 255.0
    dithered = np.where(bg[..., None], codes, dithered)
    out.update(pixelated=pixelated, dithered=dithered, outline=outline)
    if plan.line_draw:
        out["final"] = _final_lines(dithered, art["lines"], art["key"], bg, params, coverage,
                                    W, H)
    else:
        out["final"] = _final(dithered, outline, params, coverage, W, H)
    return out


def _art_stages(plan, params, pixelated, outline, bg, geometry, W, H) -> dict:
    """Issue 20's stages before the dither (docs/lines.md): the line state, the hue shift,
    the flat fill; their results by stage name (``key``: the blocks' regions)."""
    out: dict = {}
    if not (plan.lines or plan.hue_shift):
        return out
    g = block_grid(W, H, params.pixelate.pixel_size)
    depth = None
    if geometry is not None and geometry.get("ids") is not None:
        ids = np.asarray(geometry["ids"])[g.cy[:, None], g.cx[None, :]]
        key = np.where(ids > 0, np.floor(ids + 0.5), -1).astype(np.int64)
        depth = np.asarray(geometry["depth"], np.float64)[g.cy[:, None], g.cx[None, :]]
    else:
        key = np.where(bg, -1, 0).astype(np.int64)
    out["key"] = key
    if plan.lines:
        out["lines"] = line_state(outline, key, params.art, depth)
    if plan.hue_shift:
        pixelated = out["hue_shift"] = np.where(bg[..., None], pixelated,
                                                hue_shift(pixelated, params.art))
    if plan.flat_fill:
        index = dither(pixelated, params.dither.replace(mode="none"))
        out["flat_fill"] = flat_fill(pixelated, index, out["lines"]["line"], key,
                                     params.art.flat_fill)
    return out


def _final_lines(dithered, state, key, bg, params, coverage, W, H):
    """``final`` with the line stage's composite (reference/fills.py composite_blocks)."""
    from ..palettes import load_palette

    g = block_grid(W, H, params.pixelate.pixel_size)
    dp = params.dither
    pal = np.asarray(load_palette(dp.palette), np.float64) if dp.palette and \
        dp.palette != "auto" else None
    cov = np.ones(bg.shape) if coverage is None else \
        np.asarray(coverage, np.float64)[g.cy[:, None], g.cx[None, :]]
    D = np.concatenate([dithered, cov[..., None]], axis=-1)
    blocks = composite_blocks(D, state, key, params.art, params.pixelate.outline_color, pal,
                              dp.levels)
    out = np.ones((H, W, 4), dtype=np.float64)
    out[..., :3] = expand_blocks(blocks[..., :3], W, H, g.P)
    if params.output.transparent:
        out[..., 3] = expand_blocks(blocks[..., 3], W, H, g.P)
    return out
