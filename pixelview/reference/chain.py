"""The post chain of ``docs/algorithm.md`` (stages 2-10) in float64, every stage returned.

``post_chain(C, params)`` takes the display image ``C`` (H x W x 3 sRGB 0..1, background already
filled in) and returns the dict of stages: full-resolution ``gray, blur, gx, gy, magnitude, nms,
edges, subpixel`` (H x W [x 2]); block-grid ``pixelated, dithered, outline`` (nby x nbx [x 3]);
and ``final`` (H x W x 4 float RGBA, sRGB).

It walks every typed step of a plan (pixelview/chain/steps.py), the ones the GPU runs, with
one function per step type (``STEPS``, which names every type): the steps that make the display
image (G-buffer, lighting, upload) are its input ``C`` (their references are in
``reference.lighting``); the geometry outline, the dither anchors and the per-object palette
select need the camera and the scene's objects, which this chain does not take: their
references are ``reference.stable`` and ``reference.objects`` (compared by their own tests),
and a plan with one of them is refused here with a ValueError, never skipped.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..params import ChainParams
from ..chain.plan import ChainPlan, chain_plan
from ..auto_palette import auto_palette
from ..chain.steps import (AutoPaletteStep, CompositeStep, DitherAnchorStep, DitherStep,
                           EdgeStep, GBufferStep, GeometryOutlineStep, LightingStep,
                           OutlineStep, PaletteSelectStep, PixelateStep, Resolution, Step,
                           UploadStep, UpscaleStep)
from . import art_chain
from .dither import dither
from .edges import canny, geometry_edges, grayscale
from .pixelate import block_colors, block_grid, expand_blocks, outline_mask


@dataclass
class _Frame:
    """What the reference steps share: the inputs and the stages so far (``out``)."""

    C: np.ndarray
    params: ChainParams
    coverage: np.ndarray | None
    geometry: dict | None
    out: dict = field(default_factory=dict)
    palette: np.ndarray | None = None     # the frame's fitted palette ('auto')

    @property
    def size(self) -> tuple[int, int]:
        return self.C.shape[1], self.C.shape[0]

    def geometry_edges(self) -> np.ndarray:
        if self.geometry is None:
            raise ValueError(f"edge.source={self.params.edge.source!r} needs geometry=dict("
                             "depth=, normal=, ids=)")
        g = self.geometry
        return geometry_edges(g["depth"], g["normal"], g.get("ids"), self.params.edge)

    def geometry_blocks(self) -> np.ndarray:
        """The blocks holding a geometry edge pixel."""
        W, H = self.size
        return outline_mask(self.geometry_edges(), None, self.params.pixelate.pixel_size,
                            W, H, 1)


def _input(step: Step, f: _Frame) -> None:
    """The G-buffer, lighting or upload step: the display image ``C`` is what they made."""


def _elsewhere(step: Step, f: _Frame) -> None:
    raise ValueError(f"the float64 chain does not run step {step.name!r}: it needs the camera "
                     "and the scene's objects (its reference: reference.stable / "
                     "reference.objects)")


def _pixelate(step: PixelateStep, f: _Frame) -> None:
    f.out["pixelated"] = block_colors(f.C, f.out.get("edges"), f.params.pixelate, step.mode)


def _edges(step: EdgeStep, f: _Frame) -> None:
    """The Canny stages are always computed (of the image, or of the blocks on the block
    grid); ``edges`` and ``subpixel`` are those of the step's sources (geometry edges have
    offset 0; both: the union, a Canny pixel keeping its offset; none: no edges)."""
    block = step.resolution == Resolution.BLOCK
    gray = grayscale(f.out["pixelated"] if block else f.C)
    st = canny(gray, f.params.edge)
    f.out.update(gray=gray, canny_edges=st["edges"], **st)
    edges = np.zeros(gray.shape, dtype=bool)
    sp = np.zeros(gray.shape + (2,))
    if step.canny:
        edges |= st["edges"]
        if not block:
            sp = st["subpixel"]
    if step.geometry:
        if block:      # each block holding a geometry edge pixel
            edges |= f.geometry_blocks()
        else:
            f.out["geometry_edges"] = f.geometry_edges()
            edges |= f.out["geometry_edges"]
    f.out["edges"], f.out["subpixel"] = edges, sp


def _outline(step: OutlineStep, f: _Frame) -> None:
    pp = f.params.pixelate
    W, H = f.size
    if step.resolution == Resolution.BLOCK:     # each edge block is an outline block
        outline = f.out["edges"].copy()
        if step.geometry_full:
            outline |= f.geometry_blocks()
        if pp.outline_width > 1 and outline.any():
            r = pp.outline_width - 1
            outline = ndimage.binary_dilation(outline, structure=np.ones((2 * r + 1,) * 2, bool))
    else:
        g = block_grid(W, H, pp.pixel_size)
        outline = np.zeros((g.nby, g.nbx), dtype=bool)
        if step.image:      # the refined points of the Canny edges
            outline |= outline_mask(f.out["canny_edges"], f.out["subpixel"], pp.pixel_size,
                                    W, H, pp.outline_width)
        if step.geometry:
            outline |= outline_mask(f.out["geometry_edges"], None, pp.pixel_size, W, H,
                                    pp.outline_width)
    f.out["outline"] = outline


def _auto_palette(step: AutoPaletteStep, f: _Frame) -> None:
    """The 'auto' palette: fitted to the covered blocks' colours (as the GPU frame reads them
    back, pixelview/auto_palette.py)."""
    W, H = f.size
    covered = block_coverage(f.coverage, W, H, f.params.pixelate.pixel_size)
    f.palette = auto_palette(f.out["pixelated"][covered], step.colors)


def _dither(step: DitherStep, f: _Frame) -> None:
    pixelated = art_chain.colors(f)
    W, H = f.size
    dithered = dither(pixelated, f.params.dither, palette=f.palette)
    # background blocks (centre not covered) keep their colour: no pattern over empty space
    bg = ~block_coverage(f.coverage, W, H, f.params.pixelate.pixel_size)
    codes = np.floor(np.clip(pixelated, 0.0, 1.0) * 255.0 + 0.5) / 255.0
    f.out["dithered"] = np.where(bg[..., None], codes, dithered)


def _composite(step: CompositeStep, f: _Frame) -> None:
    """Stage 10 on the block grid: the outline colour over the dithered blocks (RGBA,
    ``final_blocks``); at PixelSize 1 (``step.final``) they are the frame."""
    if step.lines:
        blocks = art_chain.line_blocks(f)
    else:
        p = f.params
        W, H = f.size
        g = block_grid(W, H, p.pixelate.pixel_size)
        outline = f.out.setdefault("outline", np.zeros((g.nby, g.nbx), dtype=bool))
        oc = np.asarray(p.pixelate.outline_color, dtype=np.float64)
        blocks = np.ones((g.nby, g.nbx, 4), dtype=np.float64)
        blocks[..., :3] = np.where(outline[..., None], oc, f.out["dithered"])
        if p.output.transparent and f.coverage is not None:
            cov = np.asarray(f.coverage, dtype=np.float64)
            blocks[..., 3] = np.maximum(cov[g.cy[:, None], g.cx[None, :]],
                                        outline.astype(np.float64))
    f.out["final_blocks"] = blocks
    if step.final:
        f.out["final"] = blocks


def _upscale(step: UpscaleStep, f: _Frame) -> None:
    """The W x H frame: pixel (x, y) takes block (x // P, y // P)."""
    W, H = f.size
    f.out["final"] = expand_blocks(f.out["final_blocks"], W, H, f.params.pixelate.pixel_size)


#: the reference of every step type (see the module docstring)
STEPS = {GBufferStep: _input, LightingStep: _input, UploadStep: _input,
         PixelateStep: _pixelate, EdgeStep: _edges, OutlineStep: _outline,
         GeometryOutlineStep: _elsewhere, DitherAnchorStep: _elsewhere,
         AutoPaletteStep: _auto_palette, DitherStep: _dither,
         PaletteSelectStep: _elsewhere, CompositeStep: _composite, UpscaleStep: _upscale,
         **art_chain.STEPS}


def block_coverage(coverage, W, H, P):
    """Coverage of each block's centre pixel (nby x nbx bool); all True without coverage."""
    g = block_grid(W, H, P)
    if coverage is None:
        return np.ones((g.nby, g.nbx), dtype=bool)
    return np.asarray(coverage, dtype=bool)[g.cy[:, None], g.cx[None, :]]


def post_chain(C, params: ChainParams, coverage=None, geometry=None,
               plan: ChainPlan | None = None) -> dict:
    """Run the steps of ``plan`` on the display image ``C``.

    ``plan`` (pixelview/chain/plan.py) is what the GPU ran (``Frame.plan``) or, by default, the plan
    of ``params`` for a rendered model (``chain_plan(params, 'gbuffer')``): the reference stands
    for the chain after a G-buffer, whose ``geometry`` a caller may give or leave out.

    ``coverage`` (H x W bool, None = all covered): blocks whose centre pixel is background are
    not dithered (they keep their colour's code), and with ``output.transparent`` it gives the
    alpha of ``final`` (outline blocks are opaque);
    ``geometry = dict(depth=, normal=, ids=)`` (the G-buffer) is needed where a step finds
    geometry edges.

    Fast paths: edges on the block grid (``edge.resolution = 'block'``, or block lighting,
    which implies it and ``center`` block colours) pixelate first, without edges (so
    ``edge_aware`` = average), then run Canny on the block image: the Canny stages, ``edges``
    and ``subpixel`` are then nby x nbx, each edge block (and each block holding a geometry
    edge pixel) is an outline block.
    """
    f = _Frame(np.asarray(C, dtype=np.float64), params, coverage, geometry)
    plan = plan if plan is not None else chain_plan(params, "gbuffer")
    for step in plan.steps:
        STEPS[type(step)](step, f)
    for working in ("canny_edges", "geometry_edges", "fill"):
        f.out.pop(working, None)
    return f.out
