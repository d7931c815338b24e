"""The chain: the ordered passes, what runs for which parameters, per-pass timing.

``Pipeline.render(params)`` draws the current scene through every stage and returns a ``Frame``
whose textures stay valid until the next call. ``Pipeline.stylize(image, params)`` runs the post
chain (edges, pixelation, dither) on a 2-D image. Only the stages the parameters switch on run.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator

import moderngl
import numpy as np

from .errors import ParamError
from .gpu.context import GPU, read_texture
from .params import ChainParams
from .passes.base import Pass, Target, sweep_targets
from .passes.composite import CompositePass, UpscalePass
from .passes.anchors import DitherAnchorPass
from .passes.block_outline import BlockOutlinePass
from .passes.dither import DitherPass
from .passes.edges import CombinePass, EdgeDetector
from .passes.lighting import GBufferPass, LightingPass
from .passes.pixelate import OutlinePass, PixelatePass, block_grid
from .passes.scene_gpu import SceneGPU
from .scene.camera import Camera, fit_camera
from .scene.lights import Lights, place_lights


def turn_lights(lights: Lights, center, degrees: float) -> Lights:
    """The lights rotated about the world up axis through ``center`` (as the orbit turns the
    camera by a yaw of ``degrees``)."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    ctr = np.asarray(center, np.float64)
    pos = (lights.positions - ctr) @ R.T + ctr
    return Lights(positions=pos, I=lights.I, Ip=lights.Ip)
from .scene.model import Scene

STAGE_NAMES = ("lit", "depth", "normal", "gray", "blur", "gx", "gy", "magnitude", "nms", "edges",
               "subpixel", "pixelated", "dithered", "final")
# stages that run only when a parameter asks for them (the viewer lists them when they ran)
OPTIONAL_STAGES = ("geometry_outline", "dither_index")

# stages that share a texture with another: which channel is theirs (a stage view shows it grey)
STAGE_CHANNEL = {"depth": 3, "gx": 0, "gy": 1}
# the natural value range of each stage, mapped to black..white by a stage view
STAGE_RANGE = {"gray": (0.0, 255.0), "blur": (0.0, 255.0), "gx": (-400.0, 400.0),
               "gy": (-400.0, 400.0), "magnitude": (0.0, 400.0), "nms": (0.0, 400.0),
               "normal": (-1.0, 1.0), "subpixel": (-1.5, 1.5), "dither_index": (1.0, 64.0)}


@dataclass
class Frame:
    """One rendered frame: the stage textures (valid until the next render), timings, stats."""

    size: tuple[int, int]
    pixel_size: int
    textures: dict = field(default_factory=dict)   # stage name -> (texture, reader)
    timings: dict = field(default_factory=dict)    # ms per pass, CPU wall around ctx.finish()
    triangles: int = 0
    triangles_drawn: int = 0   # after the levels of detail (= triangles without them)
    lights: int = 0
    camera: Camera | None = None
    light_set: Lights | None = None
    gpu: GPU | None = None
    palette: np.ndarray | None = None   # the palette the dither used (n x 3 sRGB), if any
    # the W x H upscale, when the pipeline left it to be drawn on demand (``present="blocks"``):
    # the texture is made by the GPU pass the first time something asks for it; a read comes
    # from the block image, upscaled on the CPU (docs/performance.md, the path to the screen)
    upscale: object = None

    def _materialise(self, name: str) -> None:
        if name == "final" and "final" not in self.textures and self.upscale is not None:
            if self.gpu is None:
                self.textures["final"] = (self.upscale(), _unorm)
            else:
                with self.gpu.activate():
                    self.textures["final"] = (self.upscale(), _unorm)

    @property
    def display_shift(self) -> tuple[float, float]:
        """Render pixels (x right, y down) to shift the image by when showing it: the sub-block
        remainder of a snapped camera (0, 0 otherwise)."""
        if self.camera is None or not self.camera.snapped:
            return (0.0, 0.0)
        return self.camera.display_shift(self.pixel_size)

    @property
    def final(self) -> moderngl.Texture:
        self._materialise("final")
        return self.textures["final"][0]

    @property
    def presents_blocks(self) -> bool:
        """True when the final image exists as its block image only (the W x H one is made on
        demand): a viewer draws ``final_blocks`` with ``final_crop`` instead."""
        return "final" not in self.textures and self.upscale is not None

    @property
    def final_crop(self) -> tuple[float, float]:
        """The part of ``final_blocks`` (from its top-left) that the W x H final image covers:
        the block grid is ceil(W/P) x ceil(H/P) (partial blocks at the right and bottom)."""
        bw, bh = self.textures["final_blocks"][0].size
        P = self.pixel_size
        return (self.size[0] / (bw * P), self.size[1] / (bh * P))

    def stage_range(self, name: str) -> tuple[float, float]:
        """The values of stage ``name`` that a stage view maps to black and white."""
        if name == "depth" and self.camera is not None:
            return (self.camera.far, self.camera.near)     # near is bright
        return STAGE_RANGE.get(name, (0.0, 1.0))

    def stage_channel(self, name: str) -> int:
        """The channel of ``stage_texture(name)`` that holds the stage (-1: all of them)."""
        return STAGE_CHANNEL.get(name, -1)

    def final_rgba8(self) -> np.ndarray:
        """The final image as H x W x 4 uint8 (sRGB, row 0 = top): what a PNG holds."""
        if self.presents_blocks:     # the 8-bit block codes, repeated: no float round trip
            return self._repeat_blocks(self.textures["final_blocks"][0], raw=True)
        return np.rint(self.read("final") * 255.0).astype(np.uint8)

    @property
    def stages(self) -> tuple[str, ...]:
        return tuple(self.textures) + (("final",) if self.presents_blocks else ())

    def stage_texture(self, name: str) -> moderngl.Texture:
        self._materialise(name)
        if name not in self.textures:
            raise KeyError(f"stage {name!r} did not run in this frame "
                           f"(ran: {', '.join(self.textures)})")
        return self.textures[name][0]

    def read(self, name: str) -> np.ndarray:
        """The stage as float32, y-down, in the units of docs/algorithm.md."""
        if name == "final" and self.presents_blocks:
            return self._final_on_cpu()
        tex, reader = self.textures[name] if name in self.textures else (None, None)
        if tex is None:
            raise KeyError(f"stage {name!r} did not run in this frame "
                           f"(ran: {', '.join(self.textures)})")
        if self.gpu is None:
            return reader(tex)
        with self.gpu.activate():
            return reader(tex)

    def _final_on_cpu(self) -> np.ndarray:
        """The W x H final image from the block image: read back 1/P^2 of the pixels, repeat
        each block P x P times (the same bytes as the upscale pass: both nearest, both 8-bit)."""
        return self._repeat_blocks(self.textures["final_blocks"][0], raw=False)

    def _repeat_blocks(self, tex, raw: bool) -> np.ndarray:
        if self.gpu is None:
            a = read_texture(tex)
        else:
            with self.gpu.activate():
                a = read_texture(tex)
        blocks = a if raw else a.astype(np.float32) / 255.0
        P = self.pixel_size
        w, h = self.size
        bh, bw, c = blocks.shape
        big = np.broadcast_to(blocks[:, None, :, None, :], (bh, P, bw, P, c))
        return big.reshape(bh * P, bw * P, c)[:h, :w]


def _rgb(t):
    return read_texture(t)[..., :3].astype(np.float32)


def _chan(i):
    return lambda t: read_texture(t)[..., i].astype(np.float32)


def _float(t):
    return read_texture(t).astype(np.float32)


def _unorm(t):
    return read_texture(t).astype(np.float32) / 255.0


def _unorm_rgb(t):
    return read_texture(t)[..., :3].astype(np.float32) / 255.0


def _edge(t):
    a = read_texture(t)
    return ((a[..., 0] if a.ndim == 3 else a) > 127).astype(np.float32)


class _ImageInput(Pass):
    """A 2-D image as the chain's display colour, plus its greyscale (stylize)."""

    name = "image_input"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.color = Target(self.res, 4, "f1")     # 8-bit sRGB codes, as the lighting writes C
        self.gray = Target(self.res, 1, "f4")

    def upload(self, rgba: np.ndarray) -> None:
        """``rgba``: H x W x 4, float sRGB in 0..1 or uint8 codes (alpha = coverage)."""
        h, w = rgba.shape[:2]
        if rgba.dtype == np.uint8:
            codes = np.ascontiguousarray(rgba)
        else:
            codes = np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
        self.color.ensure((w, h)).write(codes.tobytes())
        self.gray_of(self.color.texture, self.gray)

    def gray_of(self, color, target: Target) -> moderngl.Texture:
        target.ensure(color.size)
        self.fullscreen("gray.frag").draw(target.fbo, {"u_color": color})
        return target.texture


class Pipeline:
    """Owns every pass and the scene upload; passed a GPU explicitly."""

    stage_names = STAGE_NAMES

    def __init__(self, gpu: GPU) -> None:
        self.gpu = gpu
        with gpu.activate():      # the passes create GPU objects (the lights' buffer)
            self._make_passes(gpu)
        self.scene: SceneGPU | None = None
        self.timing = False
        self.want_subpixel = False   # keep the sub-pixel offsets as a texture (stage view)
        self.fit_sphere = False      # frame the bounding sphere from every direction (sprites)
        self.lights_follow_yaw: float | None = None   # sprites: lights turn with camera.yaw
        # "gpu": the W x H final image drawn by the upscale pass in every frame; "blocks": only
        # the block image, the upscale made on demand (the viewer draws the block image into
        # the window with one nearest-neighbour draw; a headless read upscales on the CPU)
        self.present = "gpu"
        # levels of detail: wait for a scene's levels before its first simplified frame (a
        # headless render is the same image every time); the viewer draws the full mesh until
        # they are built on the builder's thread
        self.lod_wait = True

    def _make_passes(self, gpu: GPU) -> None:
        self.gbuffer = GBufferPass(gpu)
        self.lighting = LightingPass(gpu)
        self.edges = EdgeDetector(gpu)
        self.block_edges = EdgeDetector(gpu)
        self.pixelate = PixelatePass(gpu)
        self.outline = OutlinePass(gpu)
        self.geometry_outline = OutlinePass(gpu)
        self.dither = DitherPass(gpu)
        self.anchor = DitherAnchorPass(gpu)
        self.block_outline = BlockOutlinePass(gpu)
        self.outline_union = CombinePass(gpu)   # block grid (the edge union is full-size)
        self.composite = CompositePass(gpu)
        self.upscale = UpscalePass(gpu)
        self.image_input = _ImageInput(gpu)
        self.block_gray = Target(self.image_input.res, 1, "f4")

    # -- scene ------------------------------------------------------------------------------
    def set_scene(self, scene: Scene) -> None:
        """Upload ``scene`` (on the render thread) and release the previous one. On failure the
        previous scene stays."""
        with self.gpu.activate():
            new = SceneGPU(self.gpu, scene)
            if self.scene is not None:
                self.scene.release()
            self.scene = new

    def set_pose(self, animation: int | None, t: float = 0.0) -> None:
        """Pose the loaded scene at time ``t`` of ``scene.animations[animation]`` (None: the
        rest pose). Only transforms change; the camera keeps framing the rest pose."""
        if self.scene is None:
            return
        from .scene.animation import pose

        self.scene.pose(pose(self.scene.scene, animation, t).items)

    # -- frames -----------------------------------------------------------------------------
    def render(self, params: ChainParams, dump: bool = False, timing: bool | None = None) -> Frame:
        with self.gpu.activate():
            self.gpu.frame_index += 1
            frame = self._render(params, dump, timing)
            self._sweep()
            return frame

    def stylize(self, image: np.ndarray, params: ChainParams, timing: bool | None = None) -> Frame:
        """The post chain on a 2-D image (H x W x 3|4, uint8 sRGB or float 0..1)."""
        with self.gpu.activate():
            self.gpu.frame_index += 1
            frame = self._stylize(image, params, timing)
            self._sweep()
            return frame

    def _passes(self):
        return (self.gbuffer, self.lighting, self.pixelate, self.outline, self.geometry_outline,
                self.dither, self.anchor, self.block_outline, self.outline_union,
                self.composite, self.upscale, self.image_input,
                *self.edges.passes, *self.block_edges.passes)

    def _sweep(self) -> None:
        """Free what this frame did not use (a stage view switched off, a smaller PixelSize,
        the other hysteresis path...): GPU memory follows the current parameters."""
        sweep_targets([p.res for p in self._passes()], self.gpu.frame_index)
        for p in self._passes():
            if hasattr(p, "sweep"):
                p.sweep(self.gpu.frame_index)

    def restylize(self, params: ChainParams, timing: bool | None = None) -> Frame:
        """The post chain again on the image of the last ``stylize`` call, without uploading it
        (new parameters for a still image; the benchmark's GPU post-chain time)."""
        with self.gpu.activate():
            tex = self.image_input.color.texture
            if tex is None:
                raise ParamError("restylize needs an image: call stylize first")
            if params.edge.source in ("geometry", "both"):
                raise ParamError("edge source 'geometry' needs a 3-D model: a 2-D image has no "
                                 "depth or normals (use --edges image)")
            w, h = tex.size
            params = params.set("output", size=(w, h))
            frame = Frame(size=(w, h), pixel_size=params.pixelate.pixel_size, gpu=self.gpu)
            tick = self._ticker(frame, timing)
            frame.textures["color"] = (tex, _unorm)
            self._post(frame, tex, self.image_input.gray.texture, None, params,
                       pre_pixelated=False, tick=tick, want_subpixel=self.want_subpixel)
            return frame

    def _render(self, params: ChainParams, dump: bool, timing: bool | None) -> Frame:
        """Render the scene through the chain. ``dump`` keeps every stage (the linear ``lit``
        and the sub-pixel offsets too)."""
        w, h = params.output.size
        P = params.pixelate.pixel_size
        if self.scene is not None:
            center, radius, bounds = self.scene.center, self.scene.radius, self.scene.bounds
        else:   # no model yet: a frame of background
            center, radius, bounds = np.zeros(3), 1.0, None
        camera = fit_camera(params.camera, center, radius, (w, h), bounds, block=P,
                            sphere=self.fit_sphere)
        lights = place_lights(params.lighting, center, radius)
        if self.lights_follow_yaw is not None:
            lights = turn_lights(lights, center, params.camera.yaw - self.lights_follow_yaw)
        block_light = params.lighting.resolution == "block"
        frame = Frame(size=(w, h), pixel_size=P,
                      triangles=self.scene.triangle_count if self.scene else 0,
                      lights=len(lights), camera=camera, light_set=lights, gpu=self.gpu)
        tick = self._ticker(frame, timing)
        self.gbuffer.render(self.scene, camera, (w, h), P if block_light else 1,
                            lod=self._lod_view(params, block_light, h / P))
        if self.scene is not None:
            frame.triangles_drawn = self.scene.last_triangles
        tick("gbuffer")
        self.lighting.render(self.gbuffer, params.lighting, lights, camera, (w, h),
                             P if block_light else 1, params.output.background, write_lit=dump)
        tick("lighting")
        t = frame.textures
        if dump:
            t["lit"] = (self.lighting.lit.texture, _rgb)
        t["depth"] = (self.gbuffer.normal_depth, _chan(3))
        t["normal"] = (self.gbuffer.normal_depth, _rgb)
        t["ids"] = (self.gbuffer.ids, _float)
        t["albedo"] = (self.gbuffer.albedo, _unorm)
        t["color"] = (self.lighting.color.texture, _unorm)
        gb = (self.gbuffer.normal_depth, self.gbuffer.ids)
        # a dump keeps the offsets of this frame only: later frames do not pay for them
        self._post(frame, self.lighting.color.texture, self.lighting.gray.texture, gb, params,
                   pre_pixelated=block_light, tick=tick, want_subpixel=dump or self.want_subpixel)
        return frame

    def _lod_view(self, params: ChainParams, block_gbuffer: bool, grid_height: float):
        """This frame's level-of-detail choice (None: the full meshes)."""
        if self.scene is None or not params.lod.active(block_gbuffer):
            return None
        levels = self.scene.levels()
        if self.lod_wait:
            levels.wait()
        return levels.view(grid_height, params.lod.error)

    def _stylize(self, image: np.ndarray, params: ChainParams, timing: bool | None) -> Frame:
        img = np.asarray(image)
        if img.ndim == 2:
            img = np.repeat(img[..., None], 3, axis=2)
        if img.dtype != np.uint8:      # 8-bit codes go up as they are
            img = np.nan_to_num(np.clip(img.astype(np.float32), 0.0, 1.0), nan=0.0)
        if img.shape[2] == 3:
            one = 255 if img.dtype == np.uint8 else 1.0
            img = np.concatenate([img, np.full(img.shape[:2] + (1,), one, img.dtype)], axis=2)
        if params.edge.source in ("geometry", "both"):
            raise ParamError("edge source 'geometry' needs a 3-D model: a 2-D image has no "
                             "depth or normals (use --edges image)")
        h, w = img.shape[:2]
        params = params.set("output", size=(w, h))
        frame = Frame(size=(w, h), pixel_size=params.pixelate.pixel_size, gpu=self.gpu)
        tick = self._ticker(frame, timing)
        self.image_input.upload(img)
        tick("upload")
        frame.textures["color"] = (self.image_input.color.texture, _unorm)
        self._post(frame, self.image_input.color.texture, self.image_input.gray.texture, None,
                   params, pre_pixelated=False, tick=tick, want_subpixel=self.want_subpixel)
        return frame

    def _post(self, frame: Frame, color, gray, gbuffer, params: ChainParams,
              pre_pixelated: bool, tick, want_subpixel: bool | None = None) -> None:
        """Stages 2-10 from the display colour and its greyscale."""
        ep, pp = params.edge, params.pixelate
        P = pp.pixel_size
        t = frame.textures
        t["gray"] = (gray, _float)
        block_edges = pre_pixelated or ep.resolution == "block"
        outline = None
        if not block_edges:
            want_outline = pp.outline and ep.source in ("image", "both")
            if want_outline:
                self.outline.out.ensure(block_grid(frame.size, P))
            r = self.edges.run(gray, ep, gbuffer, tick,
                               outline=self.outline.out if want_outline else None, P=P,
                               want_subpixel=(self.want_subpixel if want_subpixel is None
                                              else want_subpixel))
            self._edge_stages(t, r)
            pixelated = self.pixelate.render(color, r.edges, pp)
            tick("pixelate")
            if pp.outline and r.edges is not None:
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
        else:
            if pre_pixelated:
                pixelated = color
                bgray = gray
            else:
                pixelated = self.pixelate.render(color, None, pp)
                tick("pixelate")
                bgray = self.image_input.gray_of(pixelated, self.block_gray)
                tick("gray")
            image_ep = ep.replace(source="image") if ep.source == "both" else ep
            block_gb = gbuffer if pre_pixelated else None
            r = self.block_edges.run(bgray, image_ep if not pre_pixelated else ep, block_gb,
                                     tick)
            self._edge_stages(t, r)
            if pp.outline and r.edges is not None:
                outline = r.edges      # on the block grid each edge block is an outline block
            if pp.outline and not pre_pixelated and ep.source in ("geometry", "both") \
                    and gbuffer is not None:
                g = self.edges.geometry.render(gbuffer[0], gbuffer[1], ep)
                gmask = self.geometry_outline.render(g, P)
                outline = gmask if outline is None else self.outline_union.render(outline, gmask)
            tick("outline")
        t["pixelated"] = (pixelated, _rgb)
        edge_class = None
        if pp.geometry_outline:
            if gbuffer is None or frame.camera is None:
                raise ParamError("geometry outlines need a 3-D model: a 2-D image has no depth "
                                 "or normals")
            edge_class = self.block_outline.render(gbuffer[0], gbuffer[1], frame.camera,
                                                   frame.size, pp, ep)
            t["geometry_outline"] = (edge_class, _unorm)
            outline = edge_class if outline is None else self.outline_union.render(outline,
                                                                                   edge_class)
            tick("geometry_outline")
        if outline is not None:
            t["outline"] = (outline, _edge)
        dp = params.dither
        thresholds = None
        if dp.anchor == "surface" or (dp.anchor == "block" and frame.camera is not None):
            if dp.anchor == "surface" and (gbuffer is None or frame.camera is None):
                raise ParamError("dither anchor 'surface' needs a 3-D model: a 2-D image has "
                                 "no surfaces (use --dither-anchor screen)")
            thresholds = self.anchor.render(dp, frame.camera, frame.size, P,
                                            gbuffer[0] if gbuffer is not None else None)
            t["dither_index"] = (thresholds, _float)
            tick("dither_anchor")
        colors = None
        if dp.palette == "auto":
            from .auto_palette import auto_palette
            blocks = read_texture(pixelated).astype(np.float64)
            if pixelated.dtype == "f1":
                blocks /= 255.0
            covered = blocks[..., 3] > 0
            colors = auto_palette(blocks[..., :3][covered], dp.auto_colors)
            tick("auto_palette")
        dithered = self.dither.render(pixelated, dp, thresholds=thresholds,
                                      edge_class=edge_class, highlight=pp.highlight,
                                      palette=colors)
        frame.palette = self.dither.palette
        t["dithered"] = (dithered, _unorm_rgb)
        tick("dither")
        blocks = self.composite.render(dithered, outline, pp, params.output)
        t["final_blocks"] = (blocks, _unorm)
        # at PixelSize 1 the block grid is the frame: no upscale pass (a full-frame copy)
        if P == 1:
            t["final"] = (blocks, _unorm)
        elif self.present == "blocks":
            frame.upscale = lambda: self.upscale.render(blocks, frame.size, P)
        else:
            t["final"] = (self.upscale.render(blocks, frame.size, P), _unorm)
        tick("final")

    @staticmethod
    def _edge_stages(t: dict, r) -> None:
        if r.blur is not None:
            t["blur"] = (r.blur, _float)
            t["gx"] = (r.grad, _chan(0))
            t["gy"] = (r.grad, _chan(1))
            t["magnitude"] = (r.magnitude, _float)
            t["nms"] = (r.nms, _float)
        if r.geometry_edges is not None:
            t["geometry_edges"] = (r.geometry_edges, _edge)
        if r.edges is not None:
            t["edges"] = (r.edges, _edge)
        if r.subpixel is not None:
            t["subpixel"] = (r.subpixel, _float)

    def _ticker(self, frame: Frame, timing: bool | None):
        on = self.timing if timing is None else timing
        if not on:
            return lambda name: None
        self.gpu.finish()
        last = [time.perf_counter()]

        def tick(name: str) -> None:
            self.gpu.finish()
            now = time.perf_counter()
            frame.timings[name] = frame.timings.get(name, 0.0) + (now - last[0]) * 1e3
            last[0] = now
        return tick

    def release(self) -> None:
        with self.gpu.activate():
            self._release()

    def _release(self) -> None:
        if self.scene is not None:
            self.scene.release()
            self.scene = None
        for p in self._passes():
            p.release()


@contextmanager
def headless_pipeline(scene: Scene | None = None, fit_sphere: bool = False,
                      **gpu_options) -> Iterator[Pipeline]:
    """A Pipeline on its own headless context (``GPU.headless(**gpu_options)``), with ``scene``
    uploaded; the pipeline and then the context are released on leaving, also on error."""
    gpu = GPU.headless(**gpu_options)
    try:
        pipe = Pipeline(gpu)
        try:
            pipe.fit_sphere = fit_sphere
            if scene is not None:
                pipe.set_scene(scene)
            yield pipe
        finally:
            pipe.release()
    finally:
        gpu.release()
