"""The chain: the passes, executing a plan (pixelview/chain/plan.py), per-pass timing.

``Pipeline.render(params, request)`` draws the current scene through every step the plan of
``params`` names and returns a ``Frame`` whose textures stay valid until the next call.
``Pipeline.stylize(image, params, request)`` runs the plan of a 2-D image (edges, pixelation,
dither). Either way the pipeline sets up one ``StageContext`` (camera, lights, scene, the
request) and the executor (pixelview/chain/executor.py) hands each typed step to the pass that runs
it (``run(step, ctx)``). The pipeline keeps no per-call switches: what a caller needs from a
frame (stages to keep, timing, framing, light placement) is the immutable ``RenderRequest``.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from typing import Iterator

import numpy as np

from ..errors import ParamError
from .frame import Frame
from ..gpu.context import GPU
from ..params import ChainParams
from ..auto_palette import AutoPaletteStage
from .executor import StageContext, execute
from ..passes.anchors import DitherAnchorPass
from ..passes.base import sweep_targets
from ..passes.composite import CompositePass, UpscalePass
from ..passes.dither import DitherPass
from ..passes.edges import EdgeDetector
from ..passes.image_input import ImageInput
from ..passes.objects import ObjectTable, PaletteSelectPass
from ..passes.lighting import GBufferPass, LightingPass, reaching_lights
from ..passes.lines import FillsPass, LinesPass
from ..passes.outlines import OutlineStage
from ..passes.outputs import collect
from ..passes.pixelate import PixelatePass
from ..passes.scene_gpu import SceneGPU
from .plan import ChainPlan, chain_plan
from .pose import REST, Pose, PoseCache
from .request import DEFAULT, RenderRequest
from .steps import (AutoPaletteStep, CompositeStep, DitherAnchorStep, DitherStep, EdgeStep,
                    FillsStep, GBufferStep, GeometryOutlineStep, LightingStep,
                    LinesStep, OutlineStep, PaletteSelectStep, PixelateStep, Resolution,
                    UploadStep, UpscaleStep)
from ..scene.camera import fit_camera
from ..scene.lights import place_lights, turn_lights
from ..scene.model import Scene
from .texels import surface_grid

__all__ = ["Frame", "Pipeline", "headless_pipeline"]


class _ByGrid:
    """The edge step's runner: one detector per grid (their targets differ in size)."""

    def __init__(self, full: EdgeDetector, block: EdgeDetector) -> None:
        self.full, self.block = full, block

    def run(self, step: EdgeStep, ctx: StageContext) -> None:
        (self.block if step.resolution == Resolution.BLOCK else self.full).run(step, ctx)


class Pipeline:
    """Owns every pass and the scene upload; passed a GPU explicitly. Sets up each frame's
    context and runs its plan's steps (``executor.execute``)."""

    def __init__(self, gpu: GPU) -> None:
        self.gpu = gpu
        self.pose = REST             # drawn where a request names no pose (``set_pose``)
        self.poses = PoseCache()     # the pose on the GPU, the last few resolved
        self._last_plan = None       # (params, inputs, plan) of the last frame (``_plan``)
        with gpu.activate():      # the passes create GPU objects (the lights' buffer)
            self._make_passes(gpu)
        self.scene: SceneGPU | None = None
        # what the passes declare they produce, in chain order
        self.outputs = collect((self.gbuffer, self.lighting, self.image_input, self.edges,
                                self.pixelate, self.outlines, self.lines, self.fills,
                                self.anchor,
                                self.dither,
                                self.composite, self.upscale))
        # who runs each typed step (pixelview/chain/steps.py)
        self.runners = {GBufferStep: self.gbuffer, LightingStep: self.lighting,
                        UploadStep: self.image_input,
                        EdgeStep: _ByGrid(self.edges, self.block_edges),
                        PixelateStep: self.pixelate, OutlineStep: self.outlines,
                        GeometryOutlineStep: self.outlines, DitherAnchorStep: self.anchor,
                        AutoPaletteStep: AutoPaletteStage(), DitherStep: self.dither,
                        PaletteSelectStep: self.palette_select, CompositeStep: self.composite,
                        UpscaleStep: self.upscale, LinesStep: self.lines,
                        FillsStep: self.fills}

    @property
    def stage_names(self) -> tuple[str, ...]:
        """The stages every rendered frame offers to a stage view, in chain order."""
        return tuple(n for n, o in self.outputs.items() if o.view == "always")

    @property
    def optional_stages(self) -> tuple[str, ...]:
        """Stages offered when a frame ran them (geometry outlines, dither anchors)."""
        return tuple(n for n, o in self.outputs.items() if o.view == "when_run")

    def stage_names_of(self, frame: Frame | None, offer: tuple = ()) -> tuple[str, ...]:
        """The stages a stage view can show for ``frame``, in chain order; ``offer``: optional
        stages offered although the frame did not run them (the next frame will)."""
        ran = (frame.stages if frame is not None else ()) + tuple(offer)
        return tuple(n for n, o in self.outputs.items()
                     if o.view == "always" or (o.view == "when_run" and n in ran))

    def _make_passes(self, gpu: GPU) -> None:
        self.gbuffer = GBufferPass(gpu)
        self.lighting = LightingPass(gpu)
        self.edges = EdgeDetector(gpu)
        self.block_edges = EdgeDetector(gpu)
        self.pixelate = PixelatePass(gpu)
        self.outlines = OutlineStage(gpu)
        self.dither = DitherPass(gpu)
        self.anchor = DitherAnchorPass(gpu)
        self.composite = CompositePass(gpu)
        self.fills = FillsPass(gpu, self.dither.ditherer)   # issue 20 (docs/lines.md)
        self.lines = LinesPass(gpu, self.fills)
        self.upscale = UpscalePass(gpu)
        self.image_input = ImageInput(gpu)
        self.objects = ObjectTable(gpu)
        self.palette_select = PaletteSelectPass(gpu)
        self.coverage = self.lighting.coverage

    # -- scene ------------------------------------------------------------------------------
    def set_scene(self, scene: Scene) -> None:
        """Upload ``scene`` (on the render thread) and release the previous one. On failure the
        previous scene stays."""
        with self.gpu.activate():
            new = SceneGPU(self.gpu, scene)
            if self.scene is not None:
                self.scene.release()
            self.scene = new
            self.pose = REST
            self.poses.reset(new)

    def clip_bounds(self, animation: int, in_place: bool = False) -> tuple[np.ndarray, float]:
        """(world AABB over the whole clip, largest vertex displacement in it) of the loaded
        scene's clip ``animation``, computed once per clip (kept by ``self.poses``)."""
        return self.poses.clip_bounds(self.scene, animation, in_place)

    def set_pose(self, animation: int | None, t: float = 0.0, in_place: bool = False,
                 framing: np.ndarray | None = None) -> None:
        """The pose later frames draw when their request names none (``RenderRequest.pose``):
        time ``t`` of ``scene.animations[animation]`` (None: the rest pose). The loaded scene
        is not changed; transforms, joint matrices and morph weights go to the GPU, no vertex
        data. The camera frames ``framing`` (a world AABB) if given, else the clip's bounds
        over its whole duration, so nothing jumps while it plays; the rest pose frames the
        scene's bounds. ``in_place``: the root's horizontal motion removed
        (docs/animation.md)."""
        self.pose = Pose(animation, t, in_place, framing)
        with self.gpu.activate():
            self.poses.apply(self.scene, self.pose)

    # -- frames -----------------------------------------------------------------------------
    def render(self, params: ChainParams, request: RenderRequest = DEFAULT) -> Frame:
        """The scene through the plan of ``params`` for a G-buffer input."""
        with self.gpu.activate():
            self.gpu.frame_index += 1
            frame = self._render(params, request)
            self._sweep()
            return frame

    def stylize(self, image: np.ndarray, params: ChainParams,
                request: RenderRequest = DEFAULT) -> Frame:
        """The post chain on a 2-D image (H x W x 3|4, uint8 sRGB or float 0..1)."""
        with self.gpu.activate():
            self.gpu.frame_index += 1
            frame = self._stylize(image, params, request)
            self._sweep()
            return frame

    def _passes(self):
        return (self.gbuffer, self.lighting, self.pixelate, *self.outlines.passes,
                *self.dither.passes, self.anchor, self.composite, self.upscale, self.image_input,
                self.objects, self.palette_select, self.coverage, *self.palette_select.dithers,
                self.lines, self.fills,
                *self.edges.passes, *self.block_edges.passes)

    def _sweep(self) -> None:
        """Free what this frame did not use (a stage view switched off, a smaller PixelSize,
        the other hysteresis path...): GPU memory follows the current parameters."""
        sweep_targets([p.res for p in self._passes()], self.gpu.frame_index)
        for p in self._passes():
            if hasattr(p, "sweep"):
                p.sweep(self.gpu.frame_index)

    def restylize(self, params: ChainParams, request: RenderRequest = DEFAULT) -> Frame:
        """The post chain again on the image of the last ``stylize`` call, without uploading it
        (new parameters for a still image; the benchmark's GPU post-chain time)."""
        with self.gpu.activate():
            tex = self.image_input.color.texture
            if tex is None:
                raise ParamError("restylize needs an image: call stylize first")
            return self._image_frame(None, tex.size, params, request)

    def _context(self, frame: Frame, params: ChainParams, plan: ChainPlan,
                 request: RenderRequest, **kw) -> StageContext:
        return StageContext(frame=frame, params=params, plan=plan, request=request,
                            outputs=self.outputs, tick=self._ticker(frame, request.timing),
                            **kw)

    def _render(self, params: ChainParams, request: RenderRequest) -> Frame:
        """Render the scene through the chain."""
        ctx = self.scene_context(params, request)
        execute(ctx.plan, self.runners, ctx)
        return ctx.frame

    def scene_context(self, params: ChainParams, request: RenderRequest) -> StageContext:
        """The plan, camera, lights and frame of the scene for ``params``, as the context the
        steps run in (``_render`` runs them all; a sprite atlas, pixelview/sprites/atlas.py, runs the
        G-buffer and lighting steps of each frame and the rest once a page)."""
        # per-object settings (docs/objects.md): what the scene's objects ask for, in the plan
        feats = self.objects.update(self.scene.scene if self.scene else None, params)
        # pixel grid 'surface': texels on the surfaces, the rest of the chain per pixel
        params, texel = surface_grid(params)
        plan = self._plan(params, "gbuffer", request, feats, texel)
        w, h = params.output.size
        P = params.pixelate.pixel_size
        pose = request.pose or self.pose
        self.poses.apply(self.scene, pose)
        if self.scene is not None:
            center, radius, bounds = self.scene.center, self.scene.radius, self.scene.bounds
        else:   # no model yet: a frame of background
            center, radius, bounds = np.zeros(3), 1.0, None
        camera = fit_camera(params.camera, center, radius, (w, h), bounds, block=P,
                            sphere=request.framing == "sphere")
        lights = place_lights(params.lighting, center, radius)
        if request.lights_yaw is not None:
            lights = turn_lights(lights, center, params.camera.view_yaw - request.lights_yaw)
        frame = Frame(size=(w, h), pixel_size=P,
                      triangles=self.scene.triangle_count if self.scene else 0,
                      lights=len(lights), camera=camera, light_set=lights, gpu=self.gpu,
                      plan=plan, request=request)
        shaded = reaching_lights(lights, params.lighting) if request.skip_unused else lights
        frame.lights_shaded = len(shaded)
        ctx = self._context(frame, params, plan, request, camera=camera, lights=shaded,
                            scene=self.scene, object_table=self.objects.texture,
                            object_palettes=tuple(self.objects.palettes))
        if request.motion and self.scene is not None:     # the previous pose and camera
            prev = fit_camera(request.previous_camera or params.camera, center, radius, (w, h),
                              bounds, block=P, sphere=request.framing == "sphere")
            ctx.motion = (self.poses.items(self.scene, request.previous_pose or pose), prev)
        ctx.lod, waited = self._lod_view(params, request, plan.pre_pixelated and P > 1, h / P)
        if waited:
            ctx.tick("lod_build")     # the wait for a scene's levels, apart from the G-buffer
        return ctx

    def _plan(self, params: ChainParams, source: str, request: RenderRequest,
              objects: frozenset = frozenset(), texel: int = 0) -> ChainPlan:
        """``chain_plan`` of this frame; the last one again where the parameters are the same
        object (frozen: the viewer and the benchmarks render one object frame after frame) and
        the rest is equal (a plan is a pure function of them: tens of microseconds a frame
        saved, docs/architecture.md "What the executor costs")."""
        key = (source, request.keep, objects, self.gpu.compute, request.present, texel)
        last = self._last_plan
        if last is not None and last[0] is params and last[1] == key:
            return last[2]
        plan = chain_plan(params, source, request.keep, objects=objects,
                          compute=self.gpu.compute, present=request.present, texel=texel)
        self._last_plan = (params, key, plan)
        return plan

    def _lod_view(self, params: ChainParams, request: RenderRequest, block_gbuffer: bool,
                  grid_height: float):
        """This frame's level-of-detail choice (None: the full meshes), and whether it waited
        for levels being built."""
        if self.scene is None or not params.lod.active(block_gbuffer):
            return None, False
        levels = self.scene.levels()
        waited = request.lod_wait and not levels.ready
        if waited:
            levels.wait()
        return levels.view(grid_height, params.lod.error), waited

    def _stylize(self, image: np.ndarray, params: ChainParams, request: RenderRequest) -> Frame:
        img = np.asarray(image)
        if img.ndim == 2:
            img = np.repeat(img[..., None], 3, axis=2)
        if img.dtype != np.uint8:      # 8-bit codes go up as they are
            img = np.nan_to_num(np.clip(img.astype(np.float32), 0.0, 1.0), nan=0.0)
        if img.shape[2] == 3:
            one = 255 if img.dtype == np.uint8 else 1.0
            img = np.concatenate([img, np.full(img.shape[:2] + (1,), one, img.dtype)], axis=2)
        h, w = img.shape[:2]
        return self._image_frame(img, (w, h), params, request)

    def _image_frame(self, img: np.ndarray | None, size: tuple[int, int], params: ChainParams,
                     request: RenderRequest) -> Frame:
        """The plan of an image of ``size`` (``img``: to upload; None: the one uploaded)."""
        ctx = self.image_context(img, size, params, request)
        execute(ctx.plan, self.runners, ctx)
        return ctx.frame

    def image_context(self, img: np.ndarray | None, size: tuple[int, int], params: ChainParams,
                      request: RenderRequest = DEFAULT) -> StageContext:
        """The plan and frame of an image of ``size`` (``img``: RGBA to upload; None: the one
        uploaded before), as the context its steps run in."""
        plan = self._plan(params, "image", request)
        params = params.set("output", size=size)
        frame = Frame(size=size, pixel_size=params.pixelate.pixel_size, gpu=self.gpu,
                      plan=plan, request=request)
        return self._context(frame, params, plan, request, image=img)

    def _ticker(self, frame: Frame, on: bool):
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
def headless_pipeline(scene: Scene | None = None, **gpu_options) -> Iterator[Pipeline]:
    """A Pipeline on its own headless context (``GPU.headless(**gpu_options)``), with ``scene``
    uploaded; the pipeline and then the context are released on leaving, also on error."""
    gpu = GPU.headless(**gpu_options)
    try:
        pipe = Pipeline(gpu)
        try:
            if scene is not None:
                pipe.set_scene(scene)
            yield pipe
        finally:
            pipe.release()
    finally:
        gpu.release()
