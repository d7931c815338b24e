"""The outline steps: the outline blocks of the edges (``OutlineStep``) and the one-block
geometry outline (``GeometryOutlineStep``), unioned on the block grid into stage 'outline'."""

from __future__ import annotations

from ..chain.steps import GeometryOutlineStep, OutlineStep, Resolution
from .block_outline import BlockOutlinePass
from .edges import CombinePass, GeometryEdgePass
from .pixelate import OutlinePass


class OutlineStage:
    """Runs both outline steps; owns the passes they draw with."""

    outputs = OutlinePass.outputs + BlockOutlinePass.outputs

    def __init__(self, gpu) -> None:
        self.codes = OutlinePass(gpu)      # the growth path's outline codes -> blocks
        self.geometry = OutlinePass(gpu)   # the blocks holding geometry edge pixels
        self.union = CombinePass(gpu)      # on the block grid (the edge union is full-size)
        self.block_outline = BlockOutlinePass(gpu)
        self.full_geometry = GeometryEdgePass(gpu)   # block edges of a full G-buffer
        self.passes = (self.codes, self.geometry, self.union, self.block_outline,
                       self.full_geometry)

    def run(self, step: OutlineStep | GeometryOutlineStep, ctx) -> None:
        if isinstance(step, GeometryOutlineStep):
            self._geometry_outline(step, ctx)
            return
        P = ctx.pixel_size
        parts = []
        if step.resolution == Resolution.FULL:
            # image edges: scattered by the compute hysteresis, or one pass over the growth
            # path's outline codes; geometry edges: the blocks holding them
            if step.image:
                parts.append(self.codes.render(ctx.get("outline_codes"), P, codes=True)
                             if step.codes else ctx.get("outline_scattered"))
            if step.geometry:
                parts.append(self.geometry.render(ctx.get("geometry_edges"), P))
        else:
            if step.edges:      # on the block grid each edge block outlines
                parts.append(ctx.get("edges"))
            if step.geometry_full:
                g = self.full_geometry.render(ctx.get("normal"), ctx.get("ids"),
                                              ctx.params.edge)
                parts.append(self.geometry.render(g, P))
        ctx.keep("outline", parts[0] if len(parts) == 1 else
                 self.union.render(parts[0], parts[1]))
        ctx.tick("outline")

    def _geometry_outline(self, step: GeometryOutlineStep, ctx) -> None:
        p = ctx.params
        edge_class = self.block_outline.render(ctx.get("normal"), ctx.get("ids"), ctx.camera,
                                               ctx.size, ctx.pixel_size, step.block_gbuffer,
                                               p.pixelate, p.edge, ctx.frame.tile,
                                               ctx.frame.tile_frame)
        ctx.keep("geometry_outline", edge_class)
        outline = ctx.get("outline")
        ctx.keep("outline", edge_class if outline is None else
                 self.union.render(outline, edge_class))
        ctx.tick("geometry_outline")

    def release(self) -> None:
        for p in self.passes:
            p.release()
