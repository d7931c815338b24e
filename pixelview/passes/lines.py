"""The pixel-art stages of issue 20 on the block grid (docs/lines.md; float64 twins in
pixelview/reference/lines.py, reference/fills.py and reference/art_chain.py):

- ``LinesPass``: the line stage's state (``shaders/common/line_state.glsl``): the outline blocks
  classified outer / inner and kept per class (``lines_init.frag``), then, with
  ``art.pixel_perfect``, the thinning (the L-corner rule, and at outline width 1 the two-wide
  rule): ``ROUNDS`` rounds of the four 2 x 2 subfields, two subfields a pass
  (``lines_thin.frag``, exact: see there; two targets in turn); with ``hue`` / ``index`` its
  first pass also writes the fills' preparation (``Prep``: the hue shift, the colour indices);
- ``FillsPass``: the ramps' hue shift and the flat fill's orphan cleanup before the dither
  (``fills.frag``: a PREP pass where the line stage did not make the preparation, one pass for
  both flat passes).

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

    def __init__(self, gpu, fills) -> None:
        super().__init__(gpu)
        self.targets = (Target(self.res, 4, "f4"), Target(self.res, 4, "f4"))
        self.fills = fills          # the fills pass: its preparation's targets (not owned)
        self._fbo = None

    def _draw(self, step: LinesStep, block, outline, art: ArtParams, outline_width: int,
              ids=None, normal_depth=None, ids_P: int = 1, objects=None, prep=None):
        """``block``: the pixelated colours (alpha = coverage) on the block grid;
        ``outline``: the outline blocks (None: no outlines); ``ids`` / ``normal_depth``: the
        G-buffer's (None for a 2-D image); ``objects``: the object table texture when objects
        have their own line or outline keys (docs/objects.md); ``prep``: the fills'
        preparation the first pass also makes (``Prep``: the fills pass's targets hold it)."""
        a, b = self.targets
        a.ensure(block.size)
        tex = {"u_block": block}
        uni = {"u_outer_on": art.outer_lines, "u_inner_on": art.inner_lines}
        defines = {"HAS_OUTLINE": outline is not None, "OUTLINE_R": outline_width - 1,
                   "HAS_IDS": ids is not None,
                   "OBJECT_LINES": ids is not None and objects is not None}
        atts = [a.texture]
        if prep is not None:
            atts += prep.bind(tex, uni, defines, block.size)
        if outline is not None:
            tex["u_outline"] = outline
        if ids is not None:
            tex["u_ids"], tex["u_normal_depth"] = ids, normal_depth
            uni["u_ids_P"] = int(ids_P)
            if objects is not None:
                tex["u_objects"] = objects
        self._fbo = mrt_framebuffer(self.res, self._fbo, *atts)
        self.fullscreen("lines_init.frag", defines).draw(self._fbo[0], tex, uni)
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
        prep = None
        if step.hue or step.index:
            prep = Prep(self.fills, p.art, step.hue, step.index, p.dither, ctx.palette)
        ctx.keep("lines", self._draw(step, ctx.get("pixelated"), ctx.get("outline"), p.art,
                                     p.pixelate.outline_width, ids, nd,
                                     1 if step.block_ids else ctx.pixel_size,
                                     ctx.objects.table if step.objects else None, prep))
        if prep is not None:
            prep.publish(ctx)
        ctx.tick("lines")


class Prep:
    """The fills' preparation of the block colours (``common/fills_prep.glsl``): the hue shift
    (``hue``) and the flat fill's colour indices (``index``: the plain quantisation of the
    dither that follows, its level table and palette, ``Ditherer.prepare``), written by the
    pass that binds it into the fills pass's targets."""

    def __init__(self, fills, art: ArtParams, hue: bool, index: bool, dither, palette):
        self.fills, self.art, self.hue, self.index = fills, art, hue, index
        self.dither, self.palette = dither, palette

    def bind(self, tex: dict, uni: dict, defines: dict, size) -> list:
        """Its uniforms, textures and defines; the textures it writes (in order)."""
        art, out = self.art, []
        defines.update(HUE=self.hue, INDEX=self.index)
        if self.hue:
            uni.update({"u_strength": art.hue_shift * HUE_CHROMA, "u_pivot": art.hue_pivot,
                        "u_shadow_dir": _direction(art.shadow_hue),
                        "u_highlight_dir": _direction(art.highlight_hue)})
            out.append(self.fills.shifted.ensure(size))
        if self.index:
            lut, pal, n = self.fills.dither.prepare(self.dither, self.palette)
            tex["u_lut"] = lut
            defines["PALETTE"] = pal is not None
            if pal is not None:
                tex["u_palette"] = pal
                uni["u_palette_size"] = n
            out.append(self.fills.index.ensure(size))
        return out

    def publish(self, ctx) -> None:
        """What the steps after it read: the shifted colours as ``pixelated`` (the frame keeps
        the pixelation's own; ``shifted``: a stage of their own), the indices as
        ``fill_index``."""
        if self.hue:
            ctx.put("pixelated", self.fills.shifted.texture)
            ctx.keep("shifted", self.fills.shifted.texture)
        if self.index:
            ctx.put("fill_index", self.fills.index.texture)


def _direction(deg: float) -> tuple[float, float]:
    return (math.cos(math.radians(deg)), math.sin(math.radians(deg)))


class FillsPass(Pass):
    """The fills step (``fills.frag``): a PREP pass where the line stage did not make the
    preparation (``Prep``: the hue shift, the colour indices), then the flat fill's
    ``FLAT_PASSES`` = 2 passes as one."""

    name = "fills"
    outputs = (Output("shifted", read_float, view="when_run"),)

    def __init__(self, gpu, dither) -> None:
        super().__init__(gpu)
        self.shifted = Target(self.res, 4, "f4")
        self.index = Target(self.res, 1, "f4")
        self.out = Target(self.res, 4, "f4")
        self._fbo = None
        self.dither = dither            # the chain's Ditherer: its tables (not owned)

    def _draw(self, block, flat: int, state=None, index=None, prep: Prep | None = None):
        """``block``: the colours (shifted where the line stage shifted them); ``state``: the
        line stage's (regions and lines; needed with ``flat``); ``index``: the colour indices
        the line stage made (None: ``prep`` makes them). Returns (colours, shifted or None)."""
        shifted = None
        if prep is not None:
            tex, uni, defines = {"u_block": block}, {}, {"PREP": True, "FLAT_MIN": 0}
            out = prep.bind(tex, uni, defines, block.size)
            if not prep.hue:            # location 0 is the colour: unshifted, a copy
                out.insert(0, self.shifted.ensure(block.size))
            self._fbo = mrt_framebuffer(self.res, self._fbo, *out)
            self.fullscreen("fills.frag", defines).draw(self._fbo[0], tex, uni)
            if prep.hue:
                block = shifted = self.shifted.texture
            if prep.index:
                index = self.index.texture
        if not flat:
            return block, shifted
        assert FLAT_PASSES == 2, "fills.frag runs the flat fill's two passes as one"
        self.out.ensure(block.size)
        self.fullscreen("fills.frag", {"FLAT_MIN": int(flat)}).draw(
            self.out.fbo, {"u_block": block, "u_index": index, "u_state": state})
        return self.out.texture, shifted

    def run(self, step: FillsStep, ctx) -> None:
        """The filled colours are what the dither reads as ``pixelated`` (the frame keeps the
        pixelation's own). Before the dither: its pattern, made after, is never taken for
        specks (docs/lines.md)."""
        p = ctx.params
        prep = None
        if step.hue or step.index:
            prep = Prep(self, p.art, step.hue, step.index, p.dither, ctx.palette)
        out, shifted = self._draw(ctx.get("pixelated"), step.flat, ctx.get("lines"),
                                   ctx.get("fill_index"), prep)
        ctx.put("pixelated", out)
        if shifted is not None:
            ctx.keep("shifted", shifted)
        ctx.tick("fills")
