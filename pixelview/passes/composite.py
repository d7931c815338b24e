"""Stage 10: outlines over the dithered blocks, then the W x H final image."""

from __future__ import annotations

from dataclasses import dataclass

from ..params import OutputParams, PixelateParams
from ..params_art import ArtParams
from ..chain.steps import CompositeStep, UpscaleStep
from .base import Pass, Target
from .outputs import Output, read_unorm


class CompositePass(Pass):
    """On the block grid: outline blocks (dilated by width - 1) take the outline colour."""

    name = "composite"
    outputs = (Output("final_blocks", read_unorm, view="never"),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f1")

    def _draw(self, dithered, outline, pix: PixelateParams, output: OutputParams,
              objects=None, lines=None):
        """``objects``: an ObjectBinding when an object has its own outline settings;
        ``lines``: a ``LineDraw`` when the line stage ran (its state replaces ``outline``)."""
        self.out.ensure(dithered.size)
        tex = {"u_dithered": dithered}
        if lines is not None:
            outline = objects = None
        if outline is not None:
            tex["u_outline"] = outline
        per_object = objects is not None and outline is not None
        defines = {"HAS_OUTLINE": outline is not None, "OUTLINE_R": pix.outline_width - 1,
                   "OBJECT_OUTLINE": per_object}
        uni = {"u_outline_color": tuple(pix.outline_color), "u_transparent": output.transparent}
        if per_object:
            objects.bind(tex, uni)
        if lines is not None:
            lines.bind(tex, uni, defines, pix)
        self.fullscreen("composite.frag", defines).draw(self.out.fbo, tex, uni)
        return self.out.texture

    def run(self, step: CompositeStep, ctx) -> None:
        p = ctx.params
        lines = None
        if step.lines:
            lines = LineDraw(ctx.get("lines"), p.art, ctx.get("palette"), ctx.palette_size,
                             p.dither.levels,
                             ctx.objects.table if step.objects and ctx.objects else None)
        blocks = self._draw(ctx.get("dithered"), ctx.get("outline"), p.pixelate, p.output,
                            ctx.objects if step.objects else None, lines)
        ctx.keep("final_blocks", blocks)
        if step.final:      # at PixelSize 1 the block grid is the frame: no upscale pass
            ctx.keep("final", blocks)
            ctx.tick("final")


@dataclass
class LineDraw:
    """What the composite draws the line stage with (issue 20; docs/lines.md): its state, the
    art parameters, for sel-out the dither's palette texture (n x 3) or its levels, and the
    object table when objects have their own outline settings (an object's ``outline_color``
    colours its lines)."""

    state: object
    art: ArtParams
    palette: object = None
    palette_size: int = 0
    levels: int = 6
    objects: object = None

    def bind(self, tex: dict, uni: dict, defines: dict, pix: PixelateParams) -> None:
        tex["u_state"] = self.state
        defines["LINE_STATE"] = True
        if self.objects is not None:
            defines["OBJECT_LINE_COLOR"] = True
            tex["u_objects"] = self.objects
        uni["u_outer_color"] = tuple(self.art.outer_color or pix.outline_color)
        uni["u_inner_color"] = tuple(self.art.inner_color or pix.outline_color)
        if self.art.line_color == "selout":
            defines["SELOUT"] = True
            uni["u_darken"] = self.art.selout_darken
            if self.palette is not None:
                defines["SELOUT_PALETTE"] = True
                tex["u_palette"] = self.palette
                uni["u_palette_size"] = int(self.palette_size)
            else:
                uni["u_levels"] = int(self.levels)


class UpscalePass(Pass):
    """Nearest-neighbour: pixel (x, y) takes block (x // P, y // P)."""

    name = "upscale"
    # at PixelSize 1 the composite's block grid is the final image
    outputs = (Output("final", read_unorm),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f1")

    def _draw(self, blocks, size, P: int):
        self.out.ensure(size)
        self.fullscreen("upscale.frag", {"PIXEL_P": int(P)}).draw(self.out.fbo, {"u_blocks": blocks})
        return self.out.texture

    def run(self, step: UpscaleStep, ctx) -> None:
        """The W x H final image; ``step.on_demand``: made when first asked for."""
        blocks, size, P = ctx.get("final_blocks"), ctx.size, ctx.pixel_size
        if step.on_demand:
            ctx.frame.defer(ctx.outputs["final"], lambda: self._draw(blocks, size, P))
        else:
            ctx.keep("final", self._draw(blocks, size, P))
        ctx.tick("final")
