"""Atlas batching of sprite frames (issue 21; docs/sprites.md, "Atlas batching").

``render_cells`` renders the frames of a sheet in pages instead of one chain run each:

1. per frame (it needs the frame's own pose, camera and lights): the pose and the plan's
   G-buffer and lighting steps, exactly as ``Pipeline.render`` runs them (at the target's
   origin: every rasterised and shaded value is the frame's own), then one pass copies the
   colour, greyscale and depth (and the normal/depth and IDs where the plan or the caller reads
   them) texel for texel into the frame's tile of a page;
2. per page: every later step of the plan (edges, hysteresis, pixelation, outlines, dither,
   composite) once over the page, and one read back.

Why the result is byte for byte the frame rendered alone. Every post stage is a function of a
bounded neighbourhood of its input (clamped at the target's edge), except the hysteresis, a
flood through candidate pixels. The background is one constant (the lighting's clear values,
which the page is cleared to as well) and has no candidates (a candidate needs a gradient
magnitude m > low >= 0; the background's is exactly 0). So a frame whose covered pixels all lie
at least ``reach(params, plan)`` inside its border sees the same values in its tile at every
stage as alone: near its border both hold the background's, and no flood crosses the
background ring. The ring is checked exactly on each frame's coverage (one read of the page);
a frame whose model comes nearer its border is cleared off the page and rendered alone, as are
the plans whose later stages read the frame's camera or the whole frame (``batch_refusal``).
Tile origins are multiples of the dither period (8 DitherSize blocks) and of PixelSize, and the
one stage that rounds a float position (the outline block of a refined edge point) rounds it
within its tile (``Frame.tile``, ``refined_block`` in shaders/common/subpixel.glsl).

Memory: a page holds at most ``page_pixels`` pixels of the lighting's output (default
``PAGE_PIXELS`` = 1,048,576 = 1024 x 1024; ``pixelview sprites --page-pixels``), whatever
the sheet's size: a longer sheet takes more pages (measured: about 70 MB more at the peak than
frame by frame, 160 MB with ``--buffers``). A frame larger than the cap (or a cap of 0) is
rendered one at a time, as before.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..buffers import block_buffers
from ..color import block_centres, to_codes
from ..chain.frame import Frame
from ..gpu.context import read_texture
from ..params import ChainParams
from ..passes.anchors import half_extent
from ..passes.base import Pass, Target, depth_test, mrt_framebuffer
from ..passes.lighting import background_gray
from ..passes.objects import ObjectBinding
from .atlas_rules import Layout, batch_refusal, layout, near_border, reach
from ..chain.request import RenderRequest
from ..chain.steps import GBufferStep, LightingStep

#: default cap of one page, in pixels of the lighting's output (``--page-pixels``)
PAGE_PIXELS = 1024 * 1024
#: the stages a cell may keep; the G-buffer ones make the page copy the G-buffer too
KEEP = ("final_blocks", "pixelated", "shifted", "depth", "normal", "ids", "lines", "outline",
        "motion")
_GBUFFER_STAGES = ("depth", "normal", "ids")


@dataclass
class FrameJob:
    """One frame of a sheet: its parameters (the cell's camera) and what poses the scene for
    it (None: the pose the scene has)."""

    params: ChainParams
    pose: Callable[[], None] | None = None
    #: its own request (an animated sheet's motion vectors: the previous frame's pose);
    #: a sheet with such jobs renders every frame alone
    request: RenderRequest | None = None
    #: what ``pose`` poses (jobs with equal keys pose the scene alike; None: its own): the
    #: frames of one pose are rendered one after another (``pose_order``), so the scene is
    #: posed and its vertices deformed once per pose, not once per frame
    key: object = None


def pose_order(jobs) -> list[int]:
    """The jobs' indices grouped by pose (``FrameJob.key``), each group in the jobs' order and
    the groups in the order of their first job: a sheet's directions share their poses (its
    jobs go per direction, per clip, per time), so each pose is set once. Every frame is
    rendered from its own pose, camera and lights whatever the order (a frame's result does
    not depend on the one before: the byte-identity tests, tests/test_atlas.py)."""
    groups: dict = {}
    for i, j in enumerate(jobs):
        groups.setdefault(("job", i) if j.key is None else ("key", j.key), []).append(i)
    return [i for g in groups.values() for i in g]


@dataclass
class Cell:
    """What a sheet keeps of one rendered frame: arrays, read back (a Frame's textures live
    only until the next render). Duck-types the Frame for ``sprites.origin_pivot`` and
    ``buffers.block_buffers``."""

    size: tuple
    pixel_size: int
    camera: object
    arrays: dict = field(default_factory=dict)
    batched: bool = False
    plan: object = None

    @property
    def stages(self) -> tuple:
        return tuple(self.arrays)

    def read(self, name: str) -> np.ndarray:
        return self.arrays[name]

    def reduced(self) -> "Cell":
        """The G-buffer stages kept at the block centres only (``buffers.block_buffers``: what
        a sheet keeps of them), so a long sheet holds blocks, not screen pixels."""
        if "depth" in self.arrays:
            m = self.arrays.get("motion")
            b = block_buffers(self)
            self.arrays.update({k: b[k] for k in _GBUFFER_STAGES})
            W, H = self.size
            P = self.pixel_size
            if m is not None and m.shape[:2] == (H, W):      # the samples at the centres
                cx, cy = block_centres(W, H, P)
                self.arrays["motion"] = m[cy][:, cx]
        return self


class AtlasPage(Pass):
    """The page's stage-1 textures (colour, greyscale, depth; the G-buffer's normal/depth and
    IDs when asked) and the pass that copies a frame into its tile."""

    name = "atlas"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.color = Target(self.res, 4, "f1")
        self.gray = Target(self.res, 1, "f4")
        self.normal_depth = Target(self.res, 4, "f4")
        self.ids = Target(self.res, 1, "f4")
        self.depth = None
        self._fbo = None

    def begin(self, size, gbuffer: bool, background_codes, background_gray: float) -> None:
        """The page at ``size``, cleared to the background a frame's lighting leaves."""
        atts = [self.color.ensure(size), self.gray.ensure(size)]
        if gbuffer:
            atts += [self.normal_depth.ensure(size), self.ids.ensure(size)]
        if self.depth is None or self.depth.size != tuple(size):
            if self.depth is not None:
                self.res.release(self.depth)
            self.depth = self.res.depth_texture(size)
            self.depth.compare_func = ""       # read as values (coverage, the copy)
        self._fbo = mrt_framebuffer(self.res, self._fbo, *atts, depth=self.depth)
        self.gbuffer = gbuffer
        self._background = (tuple(float(c) for c in background_codes), float(background_gray))
        self.clear()

    def clear(self, viewport=None) -> None:
        """The page (or the ``viewport`` x, y, w, h of it) back to the background."""
        codes, gray = self._background
        self._fbo[0].clear(0.0, 0.0, 0.0, 0.0, depth=1.0, viewport=viewport)
        self.color.fbo.clear(*codes, 0.0, viewport=viewport)
        self.gray.fbo.clear(gray, 0.0, 0.0, 0.0, viewport=viewport)

    def copy(self, ctx, origin, size) -> None:
        """The frame ``ctx`` just lit (its stages 'color', 'gray', 'normal', 'ids' and the
        G-buffer's depth) into the tile at ``origin``."""
        depth = ctx.gbuffer.depth
        depth.compare_func = ""
        tex = {"u_color": ctx.get("color"), "u_gray": ctx.get("gray"), "u_depth": depth}
        if self.gbuffer:
            tex.update(u_normal_depth=ctx.get("normal"), u_ids=ctx.get("ids"))
        fs = self.fullscreen("atlas_copy.frag", {"GBUFFER": self.gbuffer})
        with depth_test(self.gpu, "1"):
            fs.draw(self._fbo[0], tex, {"u_origin": tuple(int(v) for v in origin)},
                    viewport=tuple(int(v) for v in origin) + tuple(int(v) for v in size))

    def release(self) -> None:
        super().release()
        self.depth = None
        self._fbo = None


def _one(pipe, job: FrameJob, request: RenderRequest, keep) -> Cell:
    """``job`` rendered on its own (``Pipeline.render``), the stages of ``keep`` read back."""
    if job.pose is not None:
        job.pose()
    f = pipe.render(job.params, job.request or request)
    return Cell(f.size, f.pixel_size, f.camera, {k: f.read(k) for k in keep if k in f.stages},
                plan=f.plan).reduced()


def render_cells(pipe, jobs, request: RenderRequest, keep=("final_blocks",),
                 page_pixels: int = PAGE_PIXELS, stats: dict | None = None) -> list[Cell]:
    """Every job's frame, in order, the stages ``keep`` (of ``KEEP``) read back; the frames
    batched on atlas pages where that is byte for byte the frame alone (module docstring).
    ``stats`` (a dict, for benchmarks): seconds per phase added to it, each phase ended by
    ``ctx.finish()`` (which serialises the work: only asked for when measuring)."""
    jobs = list(jobs)
    if not jobs:
        return []
    p0 = jobs[0].params
    with pipe.gpu.activate():
        plan = pipe.scene_context(p0, request).plan
    P = p0.pixelate.pixel_size
    unit = P if plan.pre_pixelated else 1          # screen pixels per lighting texel
    w, h = p0.output.size
    lay = None
    if page_pixels > 0 and all(j.request is None for j in jobs) \
            and batch_refusal(p0, plan, request) is None and w % P == 0 \
            and h % P == 0 and pipe.scene is not None:
        align = 8 * p0.dither.dither_size * (1 if unit > 1 else P)
        lay = layout((w // unit, h // unit), align, len(jobs), page_pixels, unit)
    clock = _Clock(pipe.gpu, stats)
    if lay is None:
        if page_pixels <= 0:           # one at a time in the sheet's order, as before pages
            out = [_one(pipe, j, request, keep) for j in jobs]
        else:                          # alone, each pose set once (``pose_order``)
            out = [None] * len(jobs)
            for i in pose_order(jobs):
                out[i] = _one(pipe, jobs[i], request, keep)
        clock("alone")
        return out
    page = AtlasPage(pipe.gpu)
    try:
        return _render_pages(pipe, jobs, request, tuple(keep), plan, lay, page, unit, clock)
    finally:
        with pipe.gpu.activate():
            page.release()
            pipe.gpu.frame_index += 1       # the page-sized chain targets are freed
            pipe._sweep()


def _stage1(plan) -> tuple:
    """The steps that run per frame (they read its pose, camera and lights): the G-buffer and
    the lighting, the lighting without its coverage region (the page has its own)."""
    out = []
    for step in plan.steps:
        if isinstance(step, GBufferStep):
            out.append(step)
        elif isinstance(step, LightingStep):
            out.append(dataclasses.replace(step, maskable=False))
    return tuple(out)


class _Clock:
    """Seconds per phase into ``stats`` (nothing when None), each phase ended by a finish."""

    def __init__(self, gpu, stats: dict | None) -> None:
        self.gpu, self.stats, self.now = gpu, stats, time.perf_counter
        self.last = self.now()

    def __call__(self, phase: str) -> None:
        if self.stats is None:
            return
        with self.gpu.activate():
            self.gpu.finish()
        t = self.now()
        self.stats[phase] = self.stats.get(phase, 0.0) + t - self.last
        self.last = t


def _render_pages(pipe, jobs, request, keep, plan, lay: Layout, page: AtlasPage,
                  unit: int, clock: _Clock) -> list[Cell]:
    p0 = jobs[0].params
    P = p0.pixelate.pixel_size
    ring = reach(p0, plan)
    gbuffer = bool(plan.geometry_edges or plan.outline_geometry or plan.geometry_outline
                   or plan.objects
                   or set(keep) & set(_GBUFFER_STAGES))
    bg = p0.output.background
    bg_codes = to_codes(np.asarray(bg, np.float64), np.float64) / 255.0
    bg_gray = background_gray(bg)
    first = _stage1(plan)
    cells: list = [None] * len(jobs)
    alone = []
    request = request.replace(present="blocks")     # the page's W x H image is never needed
    order = pose_order(jobs)
    for start in range(0, len(jobs), lay.per_page):
        chunk = order[start:start + lay.per_page]
        if start and 2 * len(alone) > start:
            # most frames so far reached their border (a model that fills its frame): the
            # rest is rendered alone at once rather than lit twice
            alone += chunk
            continue
        placed = []
        with pipe.gpu.activate():
            pipe.gpu.frame_index += 1
            page.begin(lay.size, gbuffer, bg_codes, bg_gray)
            for i in chunk:
                job = jobs[i]
                if job.pose is not None:
                    job.pose()
                clock("pose")
                ctx = pipe.scene_context(job.params, request)
                clock("frame_setup")      # plan, camera, lights (Python)
                if placed and _lens(ctx.camera) != _lens(placed[0][2]):
                    alone.append(i)       # the page's geometry outlines see one lens
                    continue
                pipe.scene.deform()       # what the G-buffer pass does first (once per pose)
                clock("deform")
                for step in first:
                    pipe.runners[type(step)].run(step, ctx)
                    clock("gbuffer" if isinstance(step, GBufferStep) else "lighting")
                origin = lay.origin(len(placed))
                page.copy(ctx, origin, lay.tile)
                placed.append((i, origin, ctx.camera))
                clock("copy")
            # one read of the page: a frame whose model comes within the ring of its border is
            # cleared off the page (before the post chain: it would reach its neighbours too)
            color = read_texture(page.color.texture)
            tw, th = lay.tile
            for i, (x, y), _ in placed:
                if near_border(color[y:y + th, x:x + tw], ring):
                    alone.append(i)
                    page.clear((x, y, tw, th))
            gone = set(alone)
            placed = [c for c in placed if c[0] not in gone]
            clock("border_check")
            if not placed:
                continue
            arrays = _post_page(pipe, page, p0, plan, request, lay, unit, keep, clock,
                                placed[0][2])
        for i, (x, y), camera in placed:
            cells[i] = Cell(p0.output.size, P, camera, _slice(arrays, x, y, lay.tile, unit, P),
                            batched=True, plan=plan).reduced()
        clock("slices")
    for i in alone:
        cells[i] = _one(pipe, jobs[i], request.replace(present="gpu"), keep)
    clock("alone")
    return cells


def _lens(camera) -> tuple:
    """What the page's camera-reading stage (geometry outlines) takes from a frame's camera:
    the same for every frame of a sheet (one projection, scale and lens shift) or the frame is
    rendered alone."""
    return (half_extent(camera), bool(camera.ortho), tuple(float(v) for v in camera.pixel_offset))


def _post_page(pipe, page: AtlasPage, params, plan, request, lay: Layout, unit: int,
               keep, clock, camera) -> dict:
    """The post chain (every step after the lighting) over the page; the stages of ``keep``
    read back whole."""
    P = params.pixelate.pixel_size
    W, H = lay.size
    size = (W * unit, H * unit)
    frame = Frame(size=size, pixel_size=P, gpu=pipe.gpu, plan=plan, request=request,
                  tile=tuple(v * unit for v in lay.pitch),
                  tile_frame=tuple(v * unit for v in lay.tile))
    params = params.set("output", size=size)
    ctx = pipe._context(frame, params, plan, request, scene=pipe.scene, camera=camera,
                        object_table=pipe.objects.texture,
                        object_palettes=tuple(pipe.objects.palettes))
    ctx.keep("color", page.color.texture)
    ctx.keep("gray", page.gray.texture)
    if page.gbuffer:
        for name, tex in (("depth", page.normal_depth.texture),
                          ("normal", page.normal_depth.texture), ("ids", page.ids.texture)):
            ctx.keep(name, tex)
    if plan.objects:
        ctx.objects = ObjectBinding(pipe.objects.texture, page.ids.texture,
                                    1 if unit > 1 else P, plan.objects)
    light = plan.step(LightingStep)
    if light is not None and light.maskable and request.skip_unused:
        ctx.region = pipe.lighting.coverage.region(
            page.depth, params.edge.blur_size // 2 + 1,
            background_gray(params.output.background))
    for step in plan.steps:
        if not isinstance(step, (GBufferStep, LightingStep)):
            pipe.runners[type(step)].run(step, ctx)
    clock("post_chain")
    out = {k: frame.read(k) for k in keep if k in frame.stages}
    clock("readback")
    return out


def _slice(arrays: dict, x: int, y: int, tile, unit: int, P: int) -> dict:
    """The tile at (x, y) (lighting units) of each page array: the block grid ones
    (final_blocks, pixelated) in blocks, the G-buffer ones in the G-buffer's units."""
    out = {}
    for k, a in arrays.items():
        s = 1 if k in _GBUFFER_STAGES or unit > 1 else P     # lighting units per array texel
        out[k] = np.ascontiguousarray(a[y // s:(y + tile[1]) // s, x // s:(x + tile[0]) // s])
    return out
