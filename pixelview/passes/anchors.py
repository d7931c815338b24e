"""Stage 9a: the dither matrix entry of every block for ``dither.anchor`` 'block', 'surface' and
'world' (``docs/algorithm.md``, "Dither anchors"); 'screen' needs no pass (the dither shader
indexes the matrix by the block's own coordinates, eq. 11). 'world' reconstructs the posed world
position of each block's sample from the depth; 'surface' does the same on a scene at rest (so
a still model draws the same bytes with both) and reads the G-buffer's model anchor
(``passes/model_anchor.py``: the rest-pose position) on a posed one."""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ..params import DitherParams
from ..chain.texels import texel_cell
from ..scene.camera import Camera
from ..chain.steps import Anchor, DitherAnchorStep
from .base import Pass, Target
from .outputs import Output, read_float
from .pixelate import block_grid


def half_extent(camera: Camera) -> tuple[float, float]:
    """What the shaders reconstruct view positions with: the orthographic half width and
    height, or ``tan(fov / 2) * (aspect, 1)``."""
    if camera.ortho:
        return (camera.half_width, camera.half_height)
    t = math.tan(math.radians(camera.fovy) / 2.0)
    return (t * camera.aspect, t)


def lattice_offset(camera: Camera, nbx: int, nby: int) -> tuple[int, int]:
    """World lattice block (x right, y down) of image block (0, 0): the image block ``b`` is
    lattice block ``b + offset``. The snapped target sits at the image centre, i.e. at block
    ``(nbx // 2, nby // 2)`` of a block-aligned frame; only differences between frames matter."""
    i, j = camera.lattice
    return (int(i), int(-j))


def surface_uniforms(camera: Camera, params: DitherParams) -> dict:
    """The camera numbers of the surface anchor (shared with the reference)."""
    R = camera.view[:3, :3]                      # world -> view rotation
    return {
        "view_to_world": R.T,
        "eye_rel": camera.eye - camera.scene_center,
        "cell_rel": params.dither_size * camera.block_world / camera.scene_radius,
        "radius": camera.scene_radius,
        "z_ref": float(np.linalg.norm(camera.eye - camera.target)),
    }


class DitherAnchorPass(Pass):
    name = "dither_anchor"
    outputs = (Output("dither_index", read_float, view="when_run",
                      range=(1.0, 64.0)),)

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f4")

    def run(self, step: DitherAnchorStep, ctx) -> None:
        # surface texels: DitherSize texels a cell, of one world size (pixelview/chain/texels.py)
        fixed = texel_cell(ctx.camera, ctx.params.dither.dither_size) if ctx.plan.texel else 0.0
        ctx.keep("dither_index", self._draw(step, ctx.params.dither, ctx.camera, ctx.size,
                                            ctx.pixel_size, ctx.get("normal"),
                                            ctx.get("model_anchor"), fixed))
        ctx.tick("dither_anchor")

    def _draw(self, step: DitherAnchorStep, params: DitherParams, camera: Camera,
              full_size: tuple[int, int], P: int, normal_depth: moderngl.Texture | None = None,
              model_anchor: moderngl.Texture | None = None,
              fixed_cell: float = 0.0) -> moderngl.Texture:
        """The entries of ``step.anchor``; ``model_anchor``: the G-buffer's model anchor where
        the scene is posed (anchor 'surface'), else None; ``fixed_cell`` > 0: every cell of
        this world size (the surface texels' dither, pixelview/chain/texels.py)."""
        anchor = step.anchor
        nbx, nby = block_grid(full_size, P)
        self.out.ensure((nbx, nby))
        if anchor == Anchor.BLOCK:
            self.fullscreen("dither_anchor.frag", {"ANCHOR_BLOCK": True}).draw(
                self.out.fbo, {}, {"u_dither_size": params.dither_size,
                                   "u_offset": tuple(v % (8 * params.dither_size) for v in
                                                     lattice_offset(camera, nbx, nby))})
            return self.out.texture
        u = surface_uniforms(camera, params)
        m = np.asarray(u["view_to_world"], np.float32)
        defines = {"ANCHOR_SURFACE": True}
        textures = {"u_normal_depth": normal_depth}
        if model_anchor is not None and anchor == Anchor.SURFACE:
            defines["ANCHOR_MODEL"] = True
            textures["u_anchor"] = model_anchor
        self.fullscreen("dither_anchor.frag", defines).draw(
            self.out.fbo, textures, {
                "u_dither_size": params.dither_size,
                "u_P": P,
                "u_block_gbuffer": step.block_gbuffer,
                "u_full_size": tuple(int(v) for v in full_size),
                "u_half_extent": half_extent(camera),
                "u_ortho": camera.ortho,
                "u_pixel_offset": tuple(float(v) for v in camera.pixel_offset),
                "u_view_to_world": tuple(m.T.ravel()),   # column-major
                "u_eye_rel": tuple(float(v) for v in u["eye_rel"]),
                "u_cell_rel": float(u["cell_rel"]),
                "u_radius": float(u["radius"]),
                "u_z_ref": float(u["z_ref"]),
                "u_fixed_cell": float(fixed_cell),
            })
        return self.out.texture
