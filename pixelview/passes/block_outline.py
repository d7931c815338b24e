"""Stage 8b: geometry outlines exactly one block wide, from the G-buffer samples at the block
centres, with convex creases as highlights (``docs/algorithm.md``, "Geometry outlines")."""

from __future__ import annotations

import math

import moderngl

from ..params import EdgeParams, PixelateParams
from ..scene.camera import Camera
from .anchors import half_extent
from .base import Pass, Target
from .outputs import Output, read_unorm
from .pixelate import block_grid


class BlockOutlinePass(Pass):
    """Writes RGBA8 on the block grid: r = outline block, g = highlight block."""

    name = "block_outline"
    outputs = (Output("geometry_outline", read_unorm, view="when_run"),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f1")

    def render(self, normal_depth: moderngl.Texture, ids: moderngl.Texture, camera: Camera,
               full_size: tuple[int, int], P: int, block_gbuffer: bool, pp: PixelateParams,
               ep: EdgeParams, tile=(0, 0), frame=(0, 0)) -> moderngl.Texture:
        """``block_gbuffer``: the G-buffer has one sample per block (``P`` > 1); ``tile``,
        ``frame``: a sprite atlas page's tile pitch and frame size in pixels (``Frame.tile``):
        the view positions are those of each tile's own frame."""
        blocks = block_grid(full_size, P)
        self.out.ensure(blocks)
        self.fullscreen("block_outline.frag").draw(
            self.out.fbo, {"u_normal_depth": normal_depth, "u_id": ids}, {
                "u_P": P,
                "u_block_gbuffer": block_gbuffer,
                "u_full_size": tuple(int(v) for v in full_size),
                "u_blocks": blocks,
                "u_half_extent": half_extent(camera),
                "u_ortho": camera.ortho,
                "u_pixel_offset": tuple(float(v) for v in camera.pixel_offset),
                "u_tile": tuple(int(v) for v in tile),
                "u_frame": tuple(int(v) for v in frame),
                "u_depth_threshold": ep.depth_threshold,
                "u_cos_normal": math.cos(math.radians(ep.normal_threshold)),
                "u_use_ids": ep.object_ids,
                "u_highlight": pp.highlight > 0.0,
            })
        return self.out.texture
