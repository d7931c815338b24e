"""The pixel-art stages of issue 20 on the block grid (docs/lines.md; float64 twins in
pixelview/reference/lines.py, reference/fills.py and reference/art_chain.py):

- ``LinesPass``: the line stage's state (``shaders/common/line_state.glsl``): the outline blocks
  classified outer / inner and kept per class (``lines_init.frag``), then, with
  ``art.pixel_perfect``, the thinning (the L-corner rule, and at outline width 1 the two-wide
  rule): ``ROUNDS`` rounds of the four 2 x 2 subfields, two subfields a pass
  (``lines_thin.frag``, exact: see there; two targets in turn);
- ``FillsPass``: the ramps' hue shift and the flat fill's orphan cleanup before the dither
  (``fills.frag``: a pass for the shift and the colour indices, one for both flat passes).

The composite (passes/composite.py) draws the lines from the state.
"""

from __future__ import annotations

import math

from ..params_art import FLAT_PASSES, HUE_CHROMA, ROUNDS, SUBFIELDS, ArtParams
from ..chain.steps import FillsStep, LinesStep
from .base import Pass, Target, mrt_framebuffer
from .outputs import Output, read_float


class LinesPass(Pass):
    """RGBA32F state on the block grid: r line, g outer, b the side a removed block takes,
    a region key."""

    name = "lines"
    outputs = (Output("lines", read_float, view="when_run"),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.targets = (Target(self.res, 4, "f4"), Target(self.res, 4, "f4"))

    def _draw(self, step: LinesStep, block, outline, art: ArtParams, outline_width: int,
              ids=None, normal_depth=None, ids_P: int = 1, objects=None):
        """``block``: the pixelated colours (alpha = coverage) on the block grid;
        ``outline``: the outline blocks (None: no outlines); ``ids`` / ``normal_depth``: the
        G-buffer's (None for a 2-D image); ``objects``: the object table texture when objects
        have their own line or outline keys (docs/objects.md)."""
        a, b = self.targets
        a.ensure(block.size)
        tex = {"u_block": block}
        uni = {"u_outer_on": art.outer_lines, "u_inner_on": art.inner_lines}
        defines = {"HAS_OUTLINE": outline is not None, "OUTLINE_R": outline_width - 1,
                   "HAS_IDS": ids is not None,
                   "OBJECT_LINES": ids is not None and objects is not None}
        if outline is not None:
            tex["u_outline"] = outline
        if ids is not None:
            tex["u_ids"], tex["u_normal_depth"] = ids, normal_depth
            uni["u_ids_P"] = int(ids_P)
            if objects is not None:
                tex["u_objects"] = objects
        self.fullscreen("lines_init.frag", defines).draw(a.fbo, tex, uni)
        if step.perfect and outline is not None:
            b.ensure(block.size)
            # the two-wide rule only at width 1: a wider line was asked for
            thin = self.fullscreen("lines_thin.frag", {"TWO_WIDE": outline_width <= 1})
            for _ in range(ROUNDS):
                for first, second in zip(SUBFIELDS[0::2], SUBFIELDS[1::2]):
                    thin.draw(b.fbo, {"u_state": a.texture},
                              {"u_first": first, "u_second": second})
                    a, b = b, a
        return a.texture

    def run(self, step: LinesStep, ctx) -> None:
        p = ctx.params
        ids = nd = None
        if step.ids:
            ids, nd = ctx.get("ids"), ctx.get("normal")
        ctx.keep("lines", self._draw(step, ctx.get("pixelated"), ctx.get("outline"), p.art,
                                     p.pixelate.outline_width, ids, nd,
                                     1 if step.block_ids else ctx.pixel_size,
                                     ctx.objects.table if step.objects else None))
        ctx.tick("lines")


def _direction(deg: float) -> tuple[float, float]:
    return (math.cos(math.radians(deg)), math.sin(math.radians(deg)))


class FillsPass(Pass):
    """The fills step (``fills.frag``): one PREP pass (the hue shift, and for the flat fill each
    block's colour index, the plain quantisation of the dither that follows: its level table and
    palette, ``Ditherer.prepare``), then the flat fill's ``FLAT_PASSES`` = 2 passes as one."""

    name = "fills"

    def __init__(self, gpu, dither) -> None:
        super().__init__(gpu)
        self.shifted = Target(self.res, 4, "f4")
        self.index = Target(self.res, 1, "f4")
        self.out = Target(self.res, 4, "f4")
        self._fbo = None
        self.dither = dither            # the chain's Ditherer: its tables (not owned)

    def _draw(self, block, art: ArtParams, hue: bool, flat: int, state=None, dither=None,
              palette=None):
        """``state``: the line stage's (regions and lines; needed with ``flat``);
        ``dither``: the DitherParams whose quantisation gives the colour indices."""
        if not hue and not flat:
            return block
        assert FLAT_PASSES == 2, "fills.frag runs the flat fill's two passes as one"
        defines = {"PREP": True, "HUE": hue, "INDEX": bool(flat), "FLAT_MIN": 0}
        tex, uni = {"u_block": block}, {}
        if hue:
            uni.update({"u_strength": art.hue_shift * HUE_CHROMA, "u_pivot": art.hue_pivot,
                        "u_shadow_dir": _direction(art.shadow_hue),
                        "u_highlight_dir": _direction(art.highlight_hue)})
        out = [self.shifted.ensure(block.size)]
        if flat:
            lut, pal, n = self.dither.prepare(dither, palette)
            tex["u_lut"] = lut
            defines["PALETTE"] = pal is not None
            if pal is not None:
                tex["u_palette"] = pal
                uni["u_palette_size"] = n
            out.append(self.index.ensure(block.size))
        self._fbo = mrt_framebuffer(self.res, self._fbo, *out)
        self.fullscreen("fills.frag", defines).draw(self._fbo[0], tex, uni)
        if not flat:
            return self.shifted.texture
        self.out.ensure(block.size)
        self.fullscreen("fills.frag", {"FLAT_MIN": int(flat)}).draw(
            self.out.fbo, {"u_block": self.shifted.texture, "u_index": self.index.texture,
                           "u_state": state})
        return self.out.texture

    def run(self, step: FillsStep, ctx) -> None:
        """The filled colours are what the dither reads as ``pixelated`` (the frame keeps the
        pixelation's own). Before the dither: its pattern, made after, is never taken for
        specks (docs/lines.md)."""
        ctx.put("pixelated", self._draw(ctx.get("pixelated"), ctx.params.art, step.hue,
                                        step.flat, ctx.get("lines"), ctx.params.dither,
                                        ctx.palette))
        ctx.tick("fills")
