"""``pixelview sprites``: a model (or a folder of models) to sprite sheets with a JSON atlas
(``docs/algorithm.md``, "Sprite sheets").

    pixelview sprites MODEL --directions 8 --size 64 -o sheet.png
    pixelview sprites FOLDER -o sheets/            one sheet per model, with a progress bar
    pixelview sprites MODEL -o s.png --format png aseprite godot gif apng --trim

(files, formats, batches on processes or Dask: docs/sprites.md; writers: pixelview/sprites/export/)

Each sprite is one render of ``sprite_size x PixelSize`` screen pixels through the whole chain,
kept at block resolution (one sprite pixel = one block), with a transparent background: the
camera is orthographic and snapped unless told otherwise, and frames the bounding sphere, so
every direction has the same scale and the model's centre lands on the same block. Rows are
pitches (``sprites.pitches``, or ``camera.pitch``), columns are directions (yaw steps of
``360 / directions`` degrees from ``camera.yaw``); an animated model gets, per pitch, one row
per frame of each clip it plays (``sprites.clips``, ``--fps``: :mod:`pixelview.sprites.clips`),
one atlas tag per clip x direction with per-frame durations. The whole sheet frames the union
of its clips' bounds (fixed within a clip and direction; with the snapped camera the model's
origin stays on the block grid), ``--in-place`` removes the root motion
(docs/animation.md).

One palette for the whole sheet: a named palette or file as given; ``auto`` is fitted once to
the block colours of every sprite (first pass), written beside the sheet as ``SHEET.hex`` and
used for all sprites (second pass).

The result is a typed :class:`~pixelview.sprites.sheet.Sheet` (layers, frames with their
rectangles, pivots and times, tags), built here once; every file is written from it by
:mod:`pixelview.sprites.export` (the JSON atlas ``SHEET.json``: ``sprites/export/json_atlas.py``), and trim and scale
are functions from sheet to sheet.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .atlas import PAGE_PIXELS, FrameJob, render_cells
from ..auto_palette import auto_palette, covered_colors, write_hex
from ..buffers import block_buffers, depth_range, encode
from ..color import to_codes
from ..errors import ParamError
from .export import json_atlas as atlas
from .export.formats import write_formats
from .sheet import ClipInfo, Frame, Sheet, SheetInfo, Tag, View, scaled
from .trim import trimmed
from ..params import CameraParams, ChainParams
from ..params_sprites import parse_pitches
from ..chain.pose import Pose
from ..chain.request import RenderRequest
from ..scene.camera import fit_camera
from ..scene.readers.load import load_scene
from .checks import SheetCheck
from .clips import frame_clips, plan_clips

SPRITE_DEFAULTS = {"camera": {"projection": "orthographic", "snap": True},
                   "output": {"transparent": True}}


def sprite_params(params: ChainParams) -> ChainParams:
    """The chain parameters of one sprite: render size ``sprite_size x PixelSize``."""
    S = params.sprites.sprite_size * params.pixelate.pixel_size
    return params.set("output", size=(S, S))


def views(params: ChainParams):
    """(row, column, pitch, yaw) of every cell, rows = pitches, columns = directions."""
    sp, cam = params.sprites, params.camera
    pitches = tuple(cam.replace(pitch=p).view_pitch
                    for p in (parse_pitches(sp.pitches) or (cam.pitch,)))
    turn = 360.0 / sp.directions
    if cam.yaw_step > 0.0 and abs(turn / cam.yaw_step - round(turn / cam.yaw_step)) > 1e-9:
        raise ParamError(f"sprites.directions {sp.directions} turn by {turn:g} degrees, not a "
                         f"whole number of camera.yaw_step {cam.yaw_step:g} (use directions "
                         f"dividing {360.0 / cam.yaw_step:g})")
    out = []
    for r, pitch in enumerate(pitches):
        for c in range(sp.directions):
            out.append((r, c, pitch, cam.replace(yaw=cam.yaw + c * turn).view_yaw))
    return out, pitches


def _cell_params(params: ChainParams, pitch: float, yaw: float) -> ChainParams:
    return params.set("camera", pitch=pitch, yaw=yaw)


def _render_cell(pipe, params, request: RenderRequest):
    f = pipe.render(params, request)
    return f, f.read("final_blocks")


def _frame_jobs(pipe, params, cells, clips, animated: bool, in_place: bool,
                motion: RenderRequest | None = None) -> list:
    """The sheet's frames in the order the sheet places them: per cell, per clip, per time;
    ``motion`` (the sheet's request): each animated frame asks for its motion vectors from the
    clip's previous frame (the ``motion`` buffer)."""
    def pose(index, t):
        return lambda: pipe.set_pose(index, t, in_place, framing=pipe.scene.bounds)

    def request(clip, fr):
        if motion is None:
            return None
        return motion.replace(motion=True, previous_pose=Pose(
            clip.index, _previous_time(clip, fr, params.sprites.loop), in_place,
            pipe.scene.bounds))
    return [FrameJob(_cell_params(params, pitch, yaw), pose(clip.index, t) if animated else None,
                     request(clip, fr), (clip.index, float(t)) if animated else None)
            for _, _, pitch, yaw in cells for clip in clips for fr, t in enumerate(clip.times)]


def origin_pivot(frame) -> tuple[float, float]:
    """Where the model's origin (world 0, 0, 0) lands in a sprite, in sprite pixels (x right,
    y down, from the sprite's top-left corner): the point that stays put between frames."""
    cam = frame.camera
    clip = cam.proj @ cam.view @ np.array([0.0, 0.0, 0.0, 1.0])
    ndc = clip[:2] / clip[3] if abs(clip[3]) > 1e-12 else np.zeros(2)
    W, H = frame.size
    P = frame.pixel_size
    x = (ndc[0] + 1.0) * 0.5 * W / P
    y = (1.0 - ndc[1]) * 0.5 * H / P
    return float(np.clip(x, -1e6, 1e6)), float(np.clip(y, -1e6, 1e6))


class _SheetSetup:
    """What every sprite of a sheet shares: the scale that lets the largest view fill its cell,
    and the request: the sphere framing and (``sprites.lights = camera``) lights that turn
    with the view."""

    def __init__(self, pipe, params: ChainParams, limits=None) -> None:
        self.pipe = pipe
        # the clips first: their bounds are what the sheet frames (and fill_scale measures)
        self.clips = plan_clips(pipe.scene.scene.animations if pipe.scene is not None else [],
                                params.sprites, limits)
        self.animated = self.clips[0].index is not None
        self.warnings = frame_clips(pipe, self.clips, params.sprites.in_place)
        params = sprite_params(params)
        # a clip collapsed to a point (a joint scaled by 0) fits at a vanishing distance: kept
        # at the parameter's least, the sheet then says it shows nothing (sprite_checks)
        lo = CameraParams.__dataclass_fields__["distance"].metadata["lo"]
        self.params = params.set("camera", distance=max(
            lo, params.camera.distance * fill_scale(pipe, params)))
        self.request = RenderRequest(
            framing="sphere",
            lights_yaw=self.params.camera.view_yaw if self.params.sprites.lights == "camera" else None)

    def __enter__(self) -> ChainParams:
        return self.params

    def __exit__(self, *exc) -> None:
        if self.animated:
            self.pipe.set_pose(None)     # the rest pose and its framing again


def render_view(pipe, params: ChainParams, pitch: float, yaw: float) -> np.ndarray:
    """One sprite (S x S x 4 uint8) of the sheet ``params`` describe, rendered on its own."""
    setup = _SheetSetup(pipe, params)
    with setup as p:
        _, blocks = _render_cell(pipe, _cell_params(p, pitch, yaw), setup.request)
    S = p.sprites.sprite_size
    return to_codes(blocks)[:S, :S]


def _auto_palette(pipe, params: ChainParams, cells, request, hex_path,
                  page_pixels: int = PAGE_PIXELS) -> np.ndarray:
    """The first pass of an 'auto' sheet palette: fitted to the block colours of every view
    (after the ramps' hue shift where it runs: ``shifted``; docs/lines.md), written to
    ``hex_path``."""
    cols = []
    probe = params.set("dither", palette="")
    for f in render_cells(pipe, [FrameJob(_cell_params(probe, pitch, yaw))
                                 for _, _, pitch, yaw in cells], request,
                          ("pixelated", "shifted", "final_blocks"), page_pixels):
        blocks = f.read("shifted" if "shifted" in f.stages else "pixelated")
        cols.append(covered_colors(blocks, f.read("final_blocks"), 0.5))
    palette = auto_palette(np.concatenate(cols) if cols else np.zeros((0, 3)),
                           params.dither.auto_colors)
    if hex_path is None:
        raise ParamError("an 'auto' sprite palette needs a file to live in (hex_path)")
    write_hex(hex_path, palette)
    return palette


def _buffer_layers(bufs, shape, S: int):
    """The sheet-sized encoded buffers of [(x, y, block_buffers)] cells, on one depth range."""
    near, far = depth_range([b["depth"] for _, _, b in bufs])
    full = {"depth": np.zeros(shape, np.uint16), "normal": np.zeros(shape + (4,), np.uint8),
            "ids": np.zeros(shape, np.uint16), "lines": np.zeros(shape, np.uint8)}
    if bufs and all("motion" in b for _, _, b in bufs):      # an animated sheet's
        full["motion"] = np.zeros(shape + (4,), np.uint8)
    for x, y, b in bufs:
        enc = encode(b, near, far)
        for k in full:
            full[k][y:y + S, x:x + S] = enc[k][:S, :S]
    return full, (near, far)


def _previous_time(clip, frame: int, loop: bool) -> float:
    """The time of the frame before ``frame`` of ``clip`` (a looping clip's first frame
    follows its last; a clip played once starts from its own first frame: no motion)."""
    if frame > 0:
        return float(clip.times[frame - 1])
    return float(clip.times[-1] if loop else clip.times[0])


def render_sheet(pipe, params: ChainParams, name: str = "sprite", hex_path=None,
                 want_buffers: bool | None = None, page_pixels: int = PAGE_PIXELS,
                 limits=None) -> Sheet:
    """Render every view of the scene loaded in ``pipe`` into one :class:`Sheet`.
    ``hex_path``: where an 'auto' palette is written (None: not written). The frames are
    rendered on atlas pages of at most ``page_pixels`` pixels (pixelview/sprites/atlas.py; 0: one at
    a time), byte for byte the frames rendered alone. ``limits``: the ``LoadLimits`` whose
    ``sheet_frames`` bounds the frames (default: the defaults)."""
    setup = _SheetSetup(pipe, params, limits)
    clips, animated = setup.clips, setup.animated
    check = SheetCheck(pipe.scene.scene if pipe.scene is not None else None)
    in_place = params.sprites.in_place
    params = setup.params
    cells, pitches = views(params)
    S = params.sprites.sprite_size
    rows = sum(c.frames for c in clips)
    with setup:
        palette = None
        if params.dither.palette == "auto":
            palette = _auto_palette(pipe, params, cells, setup.request, hex_path, page_pixels)
            params = params.set("dither", palette=str(hex_path))
        image = np.zeros((len(pitches) * rows * S, params.sprites.directions * S, 4), np.uint8)
        want = params.output.buffers if want_buffers is None else want_buffers
        bufs, frames, tags = [], [], []
        keep = ("final_blocks",) + (("depth", "normal", "ids", "lines", "outline") if want
                                    else ()) + (("motion",) if want and animated else ())
        motion = setup.request if want and animated else None
        rendered = iter(render_cells(pipe, _frame_jobs(pipe, params, cells, clips, animated,
                                                       in_place, motion), setup.request, keep,
                                     page_pixels))
        for r, c, pitch, yaw in cells:
            row0 = r * rows
            for clip in clips:
                first = len(frames)
                for fr, (t, end) in enumerate(zip(clip.times, clip.ends)):
                    f = next(rendered)
                    blocks = f.read("final_blocks")
                    check.frame(clip, fr, t, in_place)
                    img = to_codes(blocks) if blocks.dtype != np.uint8 else blocks
                    x, y = c * S, (row0 + fr) * S
                    image[y:y + S, x:x + S] = img[:S, :S]
                    check.cell(clip, fr, t, img[:S, :S])
                    px, py = origin_pivot(f)
                    clip_part = f" {clip.name}" if animated and len(clips) > 1 else ""
                    frames.append(Frame(
                        f"{name}{clip_part} p{pitch:+05.1f} d{c:02d} f{fr:02d}", (x, y, S, S),
                        (0, 0), (S, S), start=t, end=end, pivot=(px / S, py / S),
                        view=View(pitch, yaw, c, clip.index, fr, t, f.camera)))
                    if want:
                        bufs.append((x, y, block_buffers(f)))
                tag = f"p{pitch:+05.1f} d{c:02d}"
                tags.append(Tag(f"{clip.name} {tag}" if animated and len(clips) > 1 else tag,
                                first, len(frames) - 1, params.sprites.loop))
                row0 += clip.frames
        if palette is None and pipe.dither.palette is not None:
            palette = pipe.dither.palette
    layers, near_far = {"color": image}, (0.0, 1.0)
    if want:
        buffers, near_far = _buffer_layers(bufs, image.shape[:2], S)
        layers.update(buffers)
    info = SheetInfo(
        directions=params.sprites.directions, pitches=tuple(pitches), frames=rows,
        animation=clips[0].name if animated else None,
        clips=tuple(ClipInfo(c.name, c.frames, c.times) for c in clips if c.index is not None),
        in_place=in_place, yaw0=params.camera.yaw, sprite_size=S,
        pixel_size=params.pixelate.pixel_size)
    return Sheet(name=name, layers=layers, frames=tuple(frames), tags=tuple(tags),
                 palette=None if palette is None else
                 to_codes(np.asarray(palette, np.float64)).reshape(-1, 3),
                 depth_range=near_far, info=info,
                 warnings=list(setup.warnings) + check.warnings(clips))


def fill_scale(pipe, params: ChainParams) -> float:
    """``camera.distance`` factor that makes the largest view fill its cell: the largest
    orthographic box fit over every view, relative to the bounding sphere (which the snapped
    sprite camera frames)."""
    sc = pipe.scene
    if sc is None or sc.bounds is None:
        return 1.0
    S = params.output.size
    halves = []
    for _, _, pitch, yaw in views(params)[0]:
        cam = fit_camera(CameraParams(projection="orthographic", yaw=yaw, pitch=pitch),
                         sc.center, sc.radius, S, sc.bounds)
        halves.append(cam.half_height)
    return float(max(halves)) / sc.radius if halves else 1.0


def write_sheet(sheet: Sheet, path, params: ChainParams, scale: int = 1) -> list[Path]:
    """The sheet PNG (parameters embedded), its atlas ``.json`` and, if rendered, the
    buffers, at ``scale`` (``export.atlas.write``). Returns the paths written."""
    return atlas.write(scaled(sheet, scale), path, params)


def model_sheet(pipe, model, params: ChainParams, hex_path=None, warn=None,
                limits=None, page_pixels: int = PAGE_PIXELS) -> Sheet:
    """Load ``model`` into ``pipe`` and render its :class:`Sheet`; ``warn(text)`` gets the
    loader's and the sheet's warnings (default: stderr); ``hex_path``: where an 'auto'
    palette is written; ``page_pixels``: the atlas page cap (``render_sheet``)."""
    def say(w) -> None:
        text = f"{Path(model).name}: {w}"
        if warn is None:
            print(f"pixelview: warning: {text}", file=sys.stderr)
        else:
            warn(text)

    scene = load_scene(model, limits)
    for w in list(scene.warnings) + list(scene.errors):
        say(w)
    pipe.set_scene(scene)
    sheet = render_sheet(pipe, params, Path(model).stem, hex_path=hex_path,
                         page_pixels=page_pixels, limits=limits)
    for w in sheet.warnings:
        say(w)
    return sheet


def sprite_model(pipe, model, out_png, params: ChainParams, scale: int = 1,
                 formats=("png",), trim: bool = False, warn=None,
                 limits=None, page_pixels: int = PAGE_PIXELS) -> list[Path]:
    """Load ``model`` into ``pipe`` and write its sheet to ``out_png`` in ``formats``
    (``export.formats``); ``trim``: frames cut to their opaque pixels. ``warn(text)`` gets the
    loader's warnings (default: stderr)."""
    out_png = Path(out_png)
    sheet = model_sheet(pipe, model, params, out_png.with_suffix(".hex"), warn, limits,
                        page_pixels)
    if trim:
        sheet = trimmed(sheet)
    return write_formats(sheet, out_png, params, formats, scale, name=Path(model).stem)
