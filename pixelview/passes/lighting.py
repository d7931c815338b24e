"""Stages 0-2: scene -> G-buffer -> lighting (paper 3.1) -> display colour and greyscale.

``GBufferPass`` rasterises the scene once (albedo, view-space normal + linear depth, object id);
``LightingPass`` evaluates eq. 1-3 per G-buffer sample and writes the display colour ``C`` and
``gray = 255 mean(C)``. At block resolution (``lighting.resolution = block``) the G-buffer has one
sample per block, placed on the block's centre pixel (``Camera.raster_proj``).
"""

from __future__ import annotations

import math

import moderngl
import numpy as np

from ..gpu.context import float32
from ..color import blocks_along, srgb_decode, to_codes
from ..param_fields import MAX_TOON_BANDS
from ..params import MAX_LIGHTS, LightingParams, toon_thresholds
from ..scene.camera import Camera
from ..scene.lights import Lights
from .base import Pass, Target, depth_test, mrt_framebuffer
from .outputs import (Output, read_channel, read_float, read_rgb,
                      read_unorm)
from .objects import ObjectBinding
from .coverage import CoverageTiles
from .scene_gpu import SceneGPU
from ..chain.steps import GBufferStep, LightingStep, Resolution
from ..chain.texels import texel_cell


def toon_defines(params: LightingParams) -> dict:
    """The compile-time switches of the toon options (docs/toon.md): none when they are off, so
    the paper's chain compiles the same program as before they existed."""
    d = {}
    if params.toon_bands >= 2:
        d["TOON_BANDS"] = int(params.toon_bands)
    if params.rim > 0.0:
        d["RIM"] = True
    return d


def toon_uniforms(params: LightingParams) -> dict:
    """Uniforms of (T1) and (T2); the rim's colour decoded and scaled in float64."""
    u = {}
    if params.toon_bands >= 2:
        u["u_toon_t"] = toon_thresholds(params)
        u["u_toon_soft"] = float(params.toon_softness)
    if params.rim > 0.0:
        u["u_rim"] = tuple(float(x) for x in params.rim * srgb_decode(params.rim_color))
        u["u_rim_power"] = float(params.rim_power)
    return u


def reaching_lights(lights: Lights, params: LightingParams) -> Lights:
    """The lights that can change a pixel (docs/performance.md, "Only used work"): a light
    whose eq. 1 factor sqrt(N) I_i and eq. 2 factor M Ks Ip_i are both 0 in float32 (what the
    shader gets) adds exactly +0 to every pixel's sum, so it never reaches the shader's loop.
    The chain's lights have no range and the specular term no falloff: no other light can be
    left out without a chance of changing a byte."""
    diffuse = float32(math.sqrt(params.N) * np.asarray(lights.I, np.float64))
    specular = float32(params.M * params.Ks * np.asarray(lights.Ip, np.float64))
    keep = (diffuse != 0.0) | (specular != 0.0)
    if keep.all():
        return lights
    return Lights(positions=lights.positions[keep], I=np.asarray(lights.I)[keep],
                  Ip=np.asarray(lights.Ip)[keep])


def texel_uniforms(camera: Camera, texel: int) -> dict:
    """The surface texels' uniforms (``gbuffer.frag``, ``TEXEL_SNAP``): the world size of the
    dither anchor's orthographic cell (``chain.texels.texel_cell``) of ``texel`` pixels."""
    return {"u_texel_cell": float(texel_cell(camera, texel))}


def background_gray(background: tuple) -> float:
    """The greyscale of every background pixel (the lighting's gray target's clear value)."""
    C = to_codes(np.asarray(background, np.float64), np.float64) / 255.0
    return float(np.float32(255.0 * C.sum() / 3.0))


class GBufferPass(Pass):
    name = "gbuffer"
    # depth: the view-space distance (its range is the camera's near..far, Frame.stage_range)
    outputs = (Output("depth", read_channel(3), channel=3), Output("normal", read_rgb,
                                                                   range=(-1.0, 1.0)),
               Output("ids", read_float, view="never"),
               Output("albedo", read_unorm, view="never"),
               # the model anchor (passes/model_anchor.py): rest-pose position, 1 + axis
               Output("model_anchor", read_float, view="never"),
               # the motion vectors (passes/motion.py): previous pixel x, y (y down), depth, 1
               Output("motion", read_float, view="when_run"),
               # surface texels (pixelview/chain/texels.py): the texel centre's view position
               Output("texel_position", read_float, view="never"),
               Output("texel_normal", read_float, view="never"))

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.albedo = None
        self.normal_depth = None
        self.ids = None
        self.depth = None
        self.fbo = None
        self._size = None
        # the model anchor and motion attachments, and the framebuffers with them, made when
        # a frame asks
        self.anchor = None
        self.motion = None
        self.texel_position = self.texel_normal = None
        self._extra_fbos: dict = {}

    def _ensure(self, size) -> None:
        if self._size == size:
            return
        for obj in (*self._extra_fbos.values(), self.anchor, self.motion, self.texel_position,
                    self.texel_normal, self.fbo, self.albedo, self.normal_depth, self.ids, self.depth):
            if obj is not None:
                self.res.release(obj)
        self.anchor = self.motion = self.texel_position = self.texel_normal = None
        self._extra_fbos = {}
        self.albedo = self.res.texture(size, 4, "f1")   # sRGB codes
        self.normal_depth = self.res.texture(size, 4, "f4")
        self.ids = self.res.texture(size, 1, "f4")
        self.depth = self.res.depth_texture(size)
        self.fbo = self.res.framebuffer([self.albedo, self.normal_depth, self.ids], self.depth)
        self._size = size

    def _draw(self, scene: SceneGPU | None, camera: Camera, full_size: tuple[int, int],
              block: int = 1, lod=None, model_anchor: bool = False,
              motion=None, texel: int = 0) -> tuple[int, int]:
        """Rasterise into a G-buffer of ``full_size`` (block = 1) or of the block grid;
        ``lod``: a ``LodView`` (levels of detail) or None (full meshes); ``model_anchor``:
        also write the model anchor (``self.anchor``); ``motion``: (previous items, previous
        ``Camera``) to also write the motion vectors (``self.motion``); either draws the full
        meshes; ``texel``: with ``model_anchor``, the attributes at the centres of surface
        texels of this many pixels (pixelview/chain/texels.py)."""
        w, h = full_size
        size = (blocks_along(w, block), blocks_along(h, block))
        self._ensure(size)
        ctx = self.gpu.ctx
        anchors = vectors = None
        if scene is not None:
            scene.deform()      # the posed items first, before the clear (SceneGPU.deform)
            if model_anchor:
                anchors = scene.model_anchors()
            if motion is not None:
                vectors = scene.motion_vectors()
                vectors.prepare(motion[0], motion[1], full_size)
        fbo = self._framebuffer(anchors is not None, vectors is not None, size,
                                bool(anchors is not None and texel))
        fbo.use()
        fbo.viewport = (0, 0) + size
        fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        if scene is not None:
            ctx.enable(moderngl.DEPTH_TEST)
            extra = anchors is not None or vectors is not None
            scene.draw(camera, camera.raster_proj(w, h, block), lod=None if extra else lod,
                       anchors=anchors, motion=vectors,
                       texels=texel_uniforms(camera, texel) if anchors and texel else None)
            ctx.disable(moderngl.DEPTH_TEST)
        return size

    def run(self, step: GBufferStep, ctx) -> None:
        """The G-buffer of ``ctx.scene`` at ``step.resolution``; with per-object settings, the
        binding the later stages read them through (``ctx.objects``)."""
        block = ctx.pixel_size if step.resolution == Resolution.BLOCK else 1
        # the rest-pose anchor exists only for a posed scene (at rest it is the world one)
        # (surface texels: at rest too, the texel centres)
        anchor = ctx.scene is not None and (step.texel > 0 or
                                            step.model_anchor and ctx.scene.posed)
        self._draw(ctx.scene, ctx.camera, ctx.size, block, lod=ctx.lod, model_anchor=anchor,
                   motion=ctx.motion, texel=step.texel)
        if anchor:
            ctx.keep("model_anchor", self.anchor)
        if anchor and step.texel:
            ctx.keep("texel_position", self.texel_position)
            ctx.keep("texel_normal", self.texel_normal)
        if ctx.motion is not None and ctx.scene is not None:
            ctx.keep("motion", self.motion)
        if ctx.scene is not None:
            ctx.frame.triangles_drawn = ctx.scene.last_triangles
        ctx.tick("gbuffer")
        ctx.gbuffer = self
        for name, tex in (("depth", self.normal_depth), ("normal", self.normal_depth),
                          ("ids", self.ids), ("albedo", self.albedo)):
            ctx.keep(name, tex)
        if ctx.plan.objects:
            ctx.objects = ObjectBinding(ctx.object_table, self.ids,
                                        1 if block > 1 else ctx.pixel_size, ctx.plan.objects)

    def _framebuffer(self, anchor: bool, motion: bool, size, texel: bool = False):
        """The G-buffer's framebuffer with the extra attachments a frame writes."""
        if not (anchor or motion):
            return self.fbo
        fbo = self._extra_fbos.get((anchor, motion, texel))
        if fbo is None:
            atts = [self.albedo, self.normal_depth, self.ids]
            if anchor:
                self.anchor = self.anchor or self.res.texture(size, 4, "f4")
                atts.append(self.anchor)
            if motion:
                self.motion = self.motion or self.res.texture(size, 4, "f4")
                atts.append(self.motion)
            if texel:
                self.texel_position = self.texel_position or self.res.texture(size, 4, "f4")
                self.texel_normal = self.texel_normal or self.res.texture(size, 4, "f4")
                atts += [self.texel_position, self.texel_normal]
            fbo = self._extra_fbos[(anchor, motion, texel)] = self.res.framebuffer(atts,
                                                                                  self.depth)
        return fbo


class LightingPass(Pass):
    name = "lighting"
    outputs = (Output("lit", read_rgb), Output("color", read_unorm, view="never"),
               Output("gray", read_float, range=(0.0, 255.0)))

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.color = Target(self.res, 4, "f1")    # C: the 8-bit display image (sRGB codes)
        self.gray = Target(self.res, 1, "f4")
        self.lit = Target(self.res, 4, "f4")
        self._fbo = None
        self.ubo = self.res.buffer(reserve=MAX_LIGHTS * 2 * 16, dynamic=True)
        self._ubo_data = None
        self.coverage = CoverageTiles(gpu)     # the tiles near covered pixels (only used work)

    def run(self, step: LightingStep, ctx) -> None:
        """Eq. 1-3 on the G-buffer that ran; where the plan allows it and the request asks for
        only used work, first the coverage region (``ctx.region``) the edges share."""
        p = ctx.params
        if step.maskable and ctx.request.skip_unused:
            ctx.region = self.coverage.region(ctx.gbuffer.depth, p.edge.blur_size // 2 + 1,
                                              background_gray(p.output.background))
            ctx.tick("coverage")
        block = ctx.pixel_size if step.resolution == Resolution.BLOCK else 1
        self._draw(ctx.gbuffer, p.lighting, ctx.lights, ctx.camera, ctx.size, block,
                   p.output.background, write_lit=step.keep_lit,
                   objects=ctx.objects if step.toon else None, region=ctx.region,
                   texel_position=ctx.get("texel_position"),
                   texel_normal=ctx.get("texel_normal"))
        ctx.tick("lighting")
        if step.keep_lit:
            ctx.keep("lit", self.lit.texture)
        ctx.keep("color", self.color.texture)
        ctx.keep("gray", self.gray.texture)

    def _targets(self, size, write_lit: bool, depth):
        atts = [self.color.ensure(size), self.gray.ensure(size)]
        if write_lit:
            atts.append(self.lit.ensure(size))
        self._fbo = mrt_framebuffer(self.res, self._fbo, *atts, depth=depth, depth_write=False)
        return self._fbo[0]

    def _clear_background(self, background: tuple, write_lit: bool) -> None:
        """Background pixels are not shaded (depth test): they keep these clear values, the
        ones lighting.frag would write there (C = the background's codes, coverage 0)."""
        C = to_codes(np.asarray(background, np.float64), np.float64) / 255.0
        self.color.fbo.clear(float(C[0]), float(C[1]), float(C[2]), 0.0)
        self.gray.fbo.clear(background_gray(background), 0.0, 0.0, 0.0)
        if write_lit:
            self.lit.fbo.clear(0.0, 0.0, 0.0, 0.0)

    def _upload_lights(self, lights: Lights, camera: Camera, params: LightingParams) -> None:
        """Per light: the view-space position, sqrt(N) I_i (eq. 1's factors) and M Ks Ip_i
        (eq. 2's), multiplied here in float64 rather than per pixel and light on the GPU."""
        n = len(lights)
        data = np.zeros((MAX_LIGHTS * 2, 4), np.float32)
        vpos = camera.to_view(lights.positions)
        data[0:2 * n:2, :3] = float32(vpos)
        data[0:2 * n:2, 3] = float32(math.sqrt(params.N) * np.asarray(lights.I, np.float64))
        data[1:2 * n:2, 0] = float32(params.M * params.Ks * np.asarray(lights.Ip, np.float64))
        raw = data.tobytes()
        if raw != self._ubo_data:
            self.ubo.orphan()         # fresh storage: a write into storage in use would wait
            self.ubo.write(raw)
            self._ubo_data = raw

    def _draw(self, gbuf: GBufferPass, params: LightingParams, lights: Lights, camera: Camera,
              full_size: tuple[int, int], block: int, background: tuple,
              write_lit: bool = False, objects=None, region=None,
              texel_position=None, texel_normal=None) -> None:
        """``objects``: an ObjectBinding when an object has its own toon bands; ``region``
        (``coverage.Region``): rasterise only its tile spans (they hold every covered pixel);
        ``texel_position``, ``texel_normal``: the surface texels' view positions and normals
        (pixelview/chain/texels.py), lit instead of the pixels'."""
        size = gbuf.albedo.size
        fbo = self._targets(size, write_lit, gbuf.depth)
        self._clear_background(background, write_lit)
        self._upload_lights(lights, camera, params)
        beta = float(params.beta)
        int_beta = int(beta) if beta == int(beta) and 1 <= beta <= 64 else False
        fs = self.fullscreen("lighting.frag", tiles=region is not None, defines={
                                               "WRITE_LIT": write_lit, "DEPTH_FAR": True,
                                               "LIGHT_COUNT": len(lights),
                                               "SPEC_POW_INT": int_beta,
                                               "HALF_LAMBERT": params.half_lambert,
                                               "ALPHA_VIEW": params.alpha == "view",
                                               "MAX_LIGHTS": MAX_LIGHTS,
                                               "TEXEL_POSITION": texel_position is not None,
                                               **toon_defines(params),
                                               **({"OBJECT_TOON": True,
                                                   "MAX_TOON_BANDS": MAX_TOON_BANDS}
                                                  if objects is not None else {})})
        if camera.ortho:
            half = (camera.half_width, camera.half_height)
        else:
            t = math.tan(math.radians(camera.fovy) / 2.0)
            half = (t * camera.aspect, t)
        if "Lights" in fs.program:     # no light reaches: the block is optimised away
            fs.program["Lights"].binding = 0
        self.ubo.bind_to_uniform_block(0)
        textures = {"u_albedo": gbuf.albedo, "u_normal_depth": gbuf.normal_depth,
                    "u_srgb_lut": self.gpu.srgb_decode_lut()}
        if texel_position is not None:
            textures["u_texel_position"] = texel_position
            textures["u_texel_normal"] = texel_normal
        uniforms = {
            "u_full_size": (float(full_size[0]), float(full_size[1])),
            "u_grid": (float(block), float(block // 2)) if block > 1 else (1.0, 0.0),
            "u_half_extent": half,
            "u_pixel_offset": tuple(float(v) for v in camera.pixel_offset),
            "u_ortho": camera.ortho,
            "u_background": tuple(background),
            "u_r2_min": (1e-3 * camera.scene_radius) ** 2,
            "u_beta": float(params.beta),
            "u_ambient": params.ambient,
            **toon_uniforms(params),
        }
        if objects is not None:
            objects.bind(textures, uniforms)
            uniforms["u_toon_soft"] = float(params.toon_softness)
        with depth_test(self.gpu, ">"):   # covered pixels only: their depth is < 1 (the clear)
            fs.draw(fbo, textures, uniforms, region=region)
