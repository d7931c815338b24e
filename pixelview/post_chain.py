"""The post chain (stages 2-10: edges, pixelation, outlines, dither anchors, dither, composite,
the final upscale) that ``Pipeline`` runs on a rendered frame's display colour and on a 2-D
image (``stylize``, ``restylize``), as its plan (pixelview/plan.py) says.

``PostChain`` is the part of ``Pipeline`` that runs these stages; it owns no GPU objects: the
passes it draws with (``self.edges``, ``self.pixelate``, ``self.dither``, ...) are made and
released by ``Pipeline``, and each stage's texture is kept on the frame by ``Pipeline._keep``.
"""

from __future__ import annotations

import numpy as np

from .frame import Frame
from .gpu.context import read_texture
from .params import ChainParams, EdgeParams
from .passes.dither import DitherPass
from .passes.edges import EdgeDetector
from .passes.pixelate import block_grid
from .plan import ChainPlan


def _detector_params(ep: EdgeParams, canny: bool, geometry: bool) -> EdgeParams:
    """``ep`` with the source the edge detector runs: the plan's decision, not the parameter's
    (on the block grid of a full-resolution G-buffer, 'both' runs Canny only)."""
    source = {(True, True): "both", (True, False): "image", (False, True): "geometry",
              (False, False): "none"}[(canny, geometry)]
    return ep if ep.source == source else ep.replace(source=source)


class PostChain:
    """Stages 2-10 of the chain, mixed into ``Pipeline`` (which holds the passes)."""

    def _post(self, frame: Frame, color, gray, gbuffer, params: ChainParams, plan: ChainPlan,
              tick, objects=None, region=None) -> None:
        """Stages 2-10 of ``plan`` from the display colour and its greyscale; ``objects``: the
        per-object settings (an ObjectBinding, docs/objects.md) or None."""
        ep, pp, dp = params.edge, params.pixelate, params.dither
        P = pp.pixel_size
        self._keep(frame, "gray", gray)
        if plan.block_edges:
            pixelated, outline = self._edges_on_blocks(frame, color, gray, gbuffer, params,
                                                       plan, tick)
        else:
            pixelated, outline = self._edges_on_pixels(frame, color, gray, gbuffer, params,
                                                       plan, tick, region)
        self._keep(frame, "pixelated", pixelated)
        edge_class = None
        if plan.geometry_outline:
            edge_class = self.block_outline.render(gbuffer[0], gbuffer[1], frame.camera,
                                                   frame.size, pp, ep)
            self._keep(frame, "geometry_outline", edge_class)
            outline = edge_class if outline is None else self.outline_union.render(outline,
                                                                                   edge_class)
            tick("geometry_outline")
        if outline is not None:
            self._keep(frame, "outline", outline)
        thresholds = None
        if plan.dither_anchor != "screen":
            thresholds = self.anchor.render(dp, frame.camera, frame.size, P,
                                            gbuffer[0] if gbuffer is not None else None)
            self._keep(frame, "dither_index", thresholds)
            tick("dither_anchor")
        colors = None
        if plan.auto_palette:
            from .auto_palette import auto_palette
            blocks = read_texture(pixelated).astype(np.float64)
            if pixelated.dtype == "f1":
                blocks /= 255.0
            covered = blocks[..., 3] > 0
            colors = auto_palette(blocks[..., :3][covered], dp.auto_colors)
            tick("auto_palette")
        dithered = self.dither.render(pixelated, dp, thresholds=thresholds,
                                      edge_class=edge_class, highlight=pp.highlight,
                                      palette=colors,
                                      objects=objects if objects and "dither" in
                                      objects.features else None)
        frame.palette = self.dither.palette
        if objects is not None and "palette" in objects.features:
            dithered = self._object_palettes(pixelated, dithered, dp, thresholds, edge_class,
                                             pp.highlight, objects)
        self._keep(frame, "dithered", dithered)
        tick("dither")
        blocks = self.composite.render(dithered, outline, pp, params.output,
                                       objects if objects and "outline" in objects.features
                                       else None)
        self._keep(frame, "final_blocks", blocks)
        # at PixelSize 1 the block grid is the frame: no upscale pass (a full-frame copy)
        if not plan.upscale:
            self._keep(frame, "final", blocks)
        elif frame.request.present == "blocks":     # the W x H texture made on demand
            frame.defer(self.outputs["final"], lambda: self.upscale.render(blocks, frame.size, P))
        else:
            self._keep(frame, "final", self.upscale.render(blocks, frame.size, P))
        tick("final")

    def _object_palettes(self, pixelated, dithered, dp, thresholds, edge_class, highlight,
                         objects):
        """Per-object palettes (docs/objects.md): the dither once more with each object
        palette, its objects' blocks selected into the chain's dither."""
        for k, spec in enumerate(self.objects.palettes, start=1):
            if len(self.object_dithers) < k:
                self.object_dithers.append(DitherPass(self.gpu))
            dk = self.object_dithers[k - 1].render(
                pixelated, dp.replace(palette=spec), thresholds=thresholds,
                edge_class=edge_class, highlight=highlight,
                objects=objects if "dither" in objects.features else None)
            dithered = self.palette_select.render(dithered, dk, k, objects)
        return dithered

    def _edges_on_pixels(self, frame, color, gray, gbuffer, params, plan: ChainPlan, tick,
                         region=None):
        """Canny (and geometry edges) on screen pixels, then pixelation with the edges; the
        outline blocks of the refined points (and of the geometry edge pixels)."""
        ep, pp = params.edge, params.pixelate
        P = pp.pixel_size
        if plan.outline_image:
            self.outline.out.ensure(block_grid(frame.size, P))
        geometry = plan.geometry_edges == "full"
        r = self.edges.run(gray, _detector_params(ep, plan.canny, geometry),
                           gbuffer if geometry else None, tick,
                           outline=self.outline.out if plan.outline_image else None, P=P,
                           want_subpixel=plan.keep_subpixel, region=region, tile=frame.tile)
        self._edge_stages(frame, self.edges, r)
        pixelated = self.pixelate.render(color, r.edges, pp)
        tick("pixelate")
        outline = None
        if plan.outline:
            # image edges: scattered by the compute hysteresis (r.outline), or one pass over
            # the growth path's outline codes; geometry edges: the blocks holding them
            parts = []
            if r.outline is not None:
                parts.append(r.outline)
            elif r.outline_codes is not None:
                parts.append(self.outline.render(r.outline_codes, P, codes=True))
            if r.geometry_edges is not None:
                parts.append(self.geometry_outline.render(r.geometry_edges, P))
            outline = parts[0] if len(parts) == 1 else \
                self.outline_union.render(parts[0], parts[1])
            tick("outline")
        return pixelated, outline

    def _edges_on_blocks(self, frame, color, gray, gbuffer, params, plan: ChainPlan, tick):
        """Pixelate first (or take the block lighting's image as it is), then Canny on the
        block grid: each edge block is an outline block."""
        ep, pp = params.edge, params.pixelate
        if plan.pre_pixelated:
            pixelated, bgray = color, gray
        else:
            pixelated = self.pixelate.render(color, None, pp)
            tick("pixelate")
            bgray = self.image_input.gray_of(pixelated, self.block_gray)
            tick("gray")
        geometry = plan.geometry_edges == "block"     # the block lighting's block G-buffer
        r = self.block_edges.run(bgray, _detector_params(ep, plan.canny, geometry),
                                 gbuffer if geometry else None, tick)
        self._edge_stages(frame, self.block_edges, r)
        outline = None
        if plan.outline and r.edges is not None:
            outline = r.edges      # on the block grid each edge block is an outline block
        if plan.outline_geometry and not plan.pre_pixelated:
            g = self.edges.geometry.render(gbuffer[0], gbuffer[1], ep)
            gmask = self.geometry_outline.render(g, pp.pixel_size)
            outline = gmask if outline is None else self.outline_union.render(outline, gmask)
        tick("outline")
        return pixelated, outline

    def _edge_stages(self, frame: Frame, detector: EdgeDetector, r) -> None:
        for name, attr in detector.RESULT.items():
            tex = getattr(r, attr)
            if tex is not None:
                self._keep(frame, name, tex)
