"""Stage 8: PixelSize blocks (block colour by centre, linear-light average or edge-aware average)
and the outline mask on the block grid from the refined edge points."""

from __future__ import annotations

import moderngl

from ..color import block_grid
from ..chain.steps import BlockColor, PixelateStep
from .base import Pass, Target
from .outputs import Output, read_edge, read_rgb


class PixelatePass(Pass):
    name = "pixelate"
    outputs = (Output("pixelated", read_rgb),)
    MODES = {BlockColor.CENTER: "MODE_CENTER", BlockColor.AVERAGE: "MODE_AVERAGE",
             BlockColor.EDGE_AWARE: "MODE_EDGE_AWARE"}

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f4")

    def run(self, step: PixelateStep, ctx) -> None:
        """Block colours of the display colour by ``step.mode`` (edge-aware: with this frame's
        edges); the block lighting's image as it is (``step.lit``)."""
        if step.lit:
            ctx.keep("pixelated", ctx.get("color"))
            return
        ctx.keep("pixelated", self._draw(ctx.get("color"), ctx.get("edges"), step.mode,
                                         ctx.pixel_size))
        ctx.tick("pixelate")

    def _draw(self, color: moderngl.Texture, edges: moderngl.Texture | None,
              mode: BlockColor, P: int) -> moderngl.Texture:
        """``edges`` are read by the edge-aware mode only."""
        self.out.ensure(block_grid(color.size, P))
        tex = {"u_color": color, "u_srgb_lut": self.gpu.srgb_decode_lut()}
        if mode == BlockColor.EDGE_AWARE:
            tex["u_edges"] = edges
        self.fullscreen("pixelate.frag", {self.MODES[mode]: True, "PIXEL_P": P}).draw(
            self.out.fbo, tex, {"u_full_size": color.size})
        return self.out.texture


class OutlinePass(Pass):
    """Outline blocks on the block grid, one fragment per block: from the growth path's outline
    codes (``codes=True``: the block holding each edge pixel's refined point) or from an edge
    map whose offsets are 0 (geometry edges: the block holding the pixel)."""

    name = "outline"
    # the block-grid outline mask, whichever pass wrote it this frame
    outputs = (Output("outline", read_edge, view="never"),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f1")

    def render(self, src: moderngl.Texture, P: int, codes: bool = False) -> moderngl.Texture:
        blocks = block_grid(src.size, P)
        self.out.ensure(blocks)
        self.fullscreen("outline.frag", {"CODES": codes, "PIXEL_P": int(P)}).draw(
            self.out.fbo, {"u_src": src}, {"u_blocks": blocks})
        return self.out.texture
