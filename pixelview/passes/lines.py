"""The pixel-art stages of issue 20 on the block grid (docs/lines.md; float64 twins in
pixelview/reference/lines.py and reference/fills.py):

- ``LinesPass``: the line stage's state (``shaders/common/line_state.glsl``): the outline blocks
  classified outer / inner and kept per class (``lines_init.frag``), then, with
  ``art.pixel_perfect``, the thinning: ``ROUNDS`` x the four 2 x 2 subfields
  (``lines_thin.frag``, two targets in turn);
- ``HueShiftPass``: the ramps' hue shift of the pixelated colours (``hue_shift.frag``);
- ``FlatFillPass``: the orphan cleanup before the dither (``flat_fill.frag``).

The composite (passes/composite.py) draws the lines from the state.
"""

from __future__ import annotations

import math

from ..params_art import ArtParams
from ..reference.fills import HUE_CHROMA
from ..reference.lines import ROUNDS, SUBFIELDS
from ..steps import FlatFillStep, HueShiftStep, LinesStep
from .base import Pass, Target
from .dither import DitherPass
from .outputs import Output, read_float


class LinesPass(Pass):
    """RGBA32F state on the block grid: r line, g outer, b the side a removed block takes,
    a region key."""

    name = "lines"
    outputs = (Output("lines", read_float, view="when_run"),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.targets = (Target(self.res, 4, "f4"), Target(self.res, 4, "f4"))

    def render(self, block, outline, art: ArtParams, outline_width: int, ids=None,
               normal_depth=None, ids_P: int = 1):
        """``block``: the pixelated colours (alpha = coverage) on the block grid;
        ``outline``: the outline blocks (None: no outlines); ``ids`` / ``normal_depth``: the
        G-buffer's (None for a 2-D image)."""
        size = block.size
        a, b = self.targets
        a.ensure(size)
        b.ensure(size)
        tex = {"u_block": block}
        uni = {"u_outer_on": art.outer_lines, "u_inner_on": art.inner_lines}
        defines = {"HAS_OUTLINE": outline is not None, "OUTLINE_R": outline_width - 1,
                   "HAS_IDS": ids is not None}
        if outline is not None:
            tex["u_outline"] = outline
        if ids is not None:
            tex["u_ids"], tex["u_normal_depth"] = ids, normal_depth
            uni["u_ids_P"] = int(ids_P)
        self.fullscreen("lines_init.frag", defines).draw(a.fbo, tex, uni)
        if art.pixel_perfect and outline is not None:
            thin = self.fullscreen("lines_thin.frag")
            for _ in range(ROUNDS):
                for sub in SUBFIELDS:
                    thin.draw(b.fbo, {"u_state": a.texture}, {"u_subfield": sub})
                    a, b = b, a
        return a.texture

    def run(self, step: LinesStep, ctx) -> None:
        p, gb = ctx.params, ctx.gbuffer
        ids = nd = None
        if gb is not None:
            ids, nd = gb.ids, gb.normal_depth
        ctx.keep("lines", self.render(ctx.get("pixelated"), ctx.get("outline"), p.art,
                                      p.pixelate.outline_width, ids, nd,
                                      1 if ctx.plan.pre_pixelated else ctx.pixel_size))
        ctx.tick("lines")


class HueShiftPass(Pass):
    name = "hue_shift"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f4")

    def render(self, block, art: ArtParams):
        self.out.ensure(block.size)

        def direction(deg):
            return (math.cos(math.radians(deg)), math.sin(math.radians(deg)))

        self.fullscreen("hue_shift.frag").draw(self.out.fbo, {"u_block": block}, {
            "u_strength": art.hue_shift * HUE_CHROMA, "u_pivot": art.hue_pivot,
            "u_shadow_dir": direction(art.shadow_hue),
            "u_highlight_dir": direction(art.highlight_hue)})
        return self.out.texture

    def run(self, step: HueShiftStep, ctx) -> None:
        """The shifted colours are what the steps after it read as ``pixelated`` (the
        frame keeps the pixelation's own)."""
        ctx.put("pixelated", self.render(ctx.get("pixelated"), ctx.params.art))
        ctx.tick("hue_shift")


class FlatFillPass(Pass):
    name = "flat_fill"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f4")
        # the plain quantisation: the colour indices (released with the pipeline's passes)
        self.index = DitherPass(gpu)

    def run(self, step: FlatFillStep, ctx) -> None:
        """Before the dither: the dither's own pattern, made after it, is never taken for
        specks (docs/lines.md)."""
        block = ctx.get("pixelated")
        index = self.index.render(block, ctx.params.dither.replace(mode="none"),
                                  palette=ctx.palette)
        ctx.put("pixelated", self.render(block, index, ctx.get("lines"), ctx.params.art))
        ctx.tick("flat_fill")

    def render(self, block, index, state, art: ArtParams):
        """``index``: the plain quantisation of ``block`` (a DitherPass with mode 'none')."""
        self.out.ensure(block.size)
        self.fullscreen("flat_fill.frag", {"FLAT_MIN": int(art.flat_fill)}).draw(
            self.out.fbo, {"u_block": block, "u_index": index, "u_state": state})
        return self.out.texture
