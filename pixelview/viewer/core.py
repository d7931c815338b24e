"""The viewer without its window: chain, parameters, loading, camera input, ImGui, screenshots.

``ViewerCore`` is what ``app.ViewerApp`` (the moderngl-window ``WindowConfig``) forwards its
events to, and what the headless soak test drives with an offscreen framebuffer: the same code
in both. Window events arrive in window pixels with the origin top-left, mouse buttons as
ImGui numbers them (0 left, 1 right, 2 middle), keys as pyglet key names.
"""

from __future__ import annotations

import functools
import os
import time
import traceback
from pathlib import Path

import moderngl
from imgui_bundle import imgui, implot

from ..errors import PixelviewError
from ..params import ChainParams
from ..chain.plan import KEEPABLE
from ..chain.request import RenderRequest
from ..scene.default import default_scene_path
from . import camera_control as cam_ctl
from .blit import ScreenBlit
from .animation import AnimationPlayer
from .follow import Follower, reset_player
from .file_browser import PRESET_EXTENSIONS, FileBrowser
from .imgui_renderer import ImGuiInput, ImGuiRenderer
from .loader import BackgroundLoader, error_line
from .objects_panel import pick_click
from .overlay import FrameStats, draw_overlay
from .panel import WIDTH as PANEL_WIDTH, Panel
from ..chain.visibility import empty_frame_warning
from .shortcuts import draw_help
from .stage_view import draw_stage
from . import actions, exports, ui
from .state import FIELDS, TIMING_EVERY, ViewerOptions, ViewerState, snapshot
from .system import is_software_renderer, rss_bytes

__all__ = ["TIMING_EVERY", "ViewerCore", "ViewerOptions", "ViewerState", "is_software_renderer",
           "rss_bytes"]

CLEAR = (0.06, 0.06, 0.08)


class ViewerCore:
    def __init__(self, gpu, pipeline, load_fn, options: ViewerOptions) -> None:
        self.gpu, self.pipeline, self.options = gpu, pipeline, options
        self.imgui_ctx = imgui.create_context()
        self.implot_ctx = implot.create_context()
        io = imgui.get_io()
        io.set_ini_filename("")
        io.config_flags &= ~imgui.ConfigFlags_.nav_enable_keyboard
        self.input = ImGuiInput()
        self.renderer = ImGuiRenderer(gpu)
        self.blit = ScreenBlit(gpu)
        if options.limits is not None:
            load_fn = functools.partial(load_fn, limits=options.limits)
        self.loader = BackgroundLoader(load_fn)
        self.follow = Follower(options.watch)
        self.panel, self.browser, self.stats = Panel(), FileBrowser(), FrameStats()
        self.player = AnimationPlayer()
        self._drawn = (None, None)       # the pose and camera of the last frame (motion)
        params = options.params or ChainParams()
        self.software = is_software_renderer(gpu)
        if options.fast_on_software and self.software:
            # llvmpipe runs the paper path at ~50 ms per 720p frame, the block-resolution fast
            # path at ~10 ms (docs/benchmarks.md): start interactive; the panel switches back
            params = params.set("lighting", resolution="block")
        if options.lod_on_software and self.software:
            # levels of detail on the fast path: dense meshes drawn for the block grid
            # (igea.ply 268k -> 17k triangles; docs/benchmarks.md, "Level of detail")
            params = params.set("lod", mode="auto")
        if options.render_size:
            params = params.set("output", size=tuple(options.render_size))
        self.view = ViewerState(params=params)   # only ``apply`` replaces it
        self.frame = None
        self._check_coverage = False    # set by a new model: warn if its first frame is empty
        self.pass_times: dict = {}    # the last frame's per-pass times (the overlay's table)
        self._pending: set[str] = set()
        self._drag: int | None = None    # the button that drags the camera
        self._press: int | None = None   # a press not yet routed (see mouse_press)
        self._held = [0.0, 0.0]          # drag motion while the press is not yet routed
        self._wheel = 0.0                # wheel notches not yet routed
        self._moved = 0.0                # pointer travel of the current press
        self._click: tuple | None = None # a left click not yet routed (object picking)
        self.menu_height = 19.0  # measured each frame by ui.menu_bar
        self.resize(options.window_size, options.window_size)
        if options.model:
            self.open(options.model)
        elif options.open_default:
            self.open(str(default_scene_path()))

    # -- events -----------------------------------------------------------------------------
    def resize(self, size, fb_size) -> None:
        self.window_size = (max(1, int(size[0])), max(1, int(size[1])))
        self.fb_size = (max(1, int(fb_size[0])), max(1, int(fb_size[1])))
        self.input.resize(self.window_size, self.fb_size)

    def mouse_move(self, x, y) -> None:
        self.input.mouse_pos(x, y)

    # Whether a press or a wheel turn belongs to ImGui or to the camera is decided after
    # ImGui's next new_frame() has seen it (io.want_capture_mouse is only right then: the pointer
    # may have moved onto the panel in the same batch of events); until then it is held.
    def mouse_press(self, x, y, button: int) -> None:
        self.input.mouse_pos(x, y)
        self.input.mouse_button(button, True)
        if self._drag is None and self._press is None:
            self._press, self._held = button, [0.0, 0.0]
            self._moved = 0.0

    def mouse_release(self, x, y, button: int) -> None:
        self.input.mouse_pos(x, y)
        self.input.mouse_button(button, False)
        if button == 0 and self._moved < 3.0 and (self._drag == 0 or self._press == 0):
            self._click = (x, y)   # a click, not a drag: picks the object (after new_frame)
        if self._drag == button:
            self._drag = None
        if self._press == button:  # pressed and released within one frame: a click
            self._press = None

    def mouse_drag(self, x, y, dx, dy) -> None:
        self.input.mouse_pos(x, y)
        self._moved += abs(dx) + abs(dy)
        if self._press is not None:
            self._held[0] += dx
            self._held[1] += dy
        else:
            self._move_camera(self._drag, dx, dy)

    def _move_camera(self, button, dx, dy) -> None:
        if button == 0:
            self._set_camera(cam_ctl.orbit(self.params.camera, dx, dy))
        elif button in (1, 2):
            self._set_camera(cam_ctl.pan(self.params.camera, dx, dy, self.window_size[1]))

    def scroll(self, dx, dy) -> None:
        self.input.wheel(dx, dy)
        self._wheel += dy

    def _pick(self) -> None:
        """A left click on the view (not on ImGui, not a drag) selects the object under it."""
        click, self._click = self._click, None
        if click is not None and not self.input.wants_mouse:
            pick_click(self, *click)

    def _route_pointer(self) -> None:
        """After new_frame: give held presses and wheel turns to the camera unless ImGui took
        them."""
        captured = self.input.wants_mouse
        if self._press is not None:
            if not captured:
                self._drag = self._press
                self._move_camera(self._drag, *self._held)
            self._press = None
        if self._wheel and not captured:
            self._set_camera(cam_ctl.zoom(self.params.camera, self._wheel))
        self._wheel = 0.0

    def key(self, name: str, down: bool, ctrl: bool = False, shift: bool = False) -> None:
        self.input.key(name, down)
        if down and not imgui.get_io().want_text_input:
            a = actions.find(name, ctrl, shift)
            if a is not None:
                self.do(a.name)

    def text(self, chars: str) -> None:
        self.input.text(chars)

    def drop(self, paths) -> None:
        """Files dropped on the window: the first one is loaded (a .json/.png as a preset)."""
        for p in paths:
            p = os.fspath(p)
            if p.lower().endswith(PRESET_EXTENSIONS):
                self.load_preset(p)
            else:
                self.open(p)
            break

    # -- the state and the actions ----------------------------------------------------------
    def apply(self, changes: dict | None = None, **more) -> None:
        """Replace the viewer's state (``self.view``) with what an action, a panel, a menu or
        a banner asked for: ``changes`` and ``more``, field -> new value."""
        changes = {**(changes or {}), **more}
        if changes:
            self.view = self.view.replace(**changes)

    def _set_camera(self, cam) -> None:
        self.apply(params=self.params.replace(camera=cam))

    def do(self, action: str) -> None:
        """Run the action ``action`` of the registry (viewer/actions.py): shortcuts, menu items
        and buttons all come here; an unknown name is a ValueError."""
        a = actions.get(action)
        if a.deferred:
            self._pending.add(a.name)
        else:
            self.apply(a.run(self))

    def next_stage(self, step: int) -> str:
        """The next (``step`` = 1) or previous (-1) stage of the chain from the one shown."""
        names = list(self.stage_names())
        i = names.index(self.stage) if self.stage in names else len(names) - 1
        return names[(i + step) % len(names)]

    def open(self, path) -> None:
        """Start parsing a model off the render thread; the current model stays meanwhile."""
        self.loader.request(path)

    def load_preset(self, path) -> None:
        self.apply(exports.load_preset(self, path))

    def show_error(self, text: str) -> None:
        self.apply(error=text)
        print(f"pixelview: error: {text}", flush=True)

    def say(self, text: str, seconds: float = 8.0) -> None:
        self.apply(message=(text, time.perf_counter() + seconds))
        print(f"pixelview: {text}", flush=True)

    # -- one frame ----------------------------------------------------------------------------
    def view_rect(self) -> tuple[int, int, int, int]:
        """The part of the framebuffer the image goes in, ``(x, y, w, h)`` from its bottom-left:
        right of the panel, below the menu bar."""
        sx = self.fb_size[0] / self.window_size[0]
        sy = self.fb_size[1] / self.window_size[1]
        left = int(PANEL_WIDTH * sx) if self.show_panel else 0
        top = int(self.menu_height * sy)
        return left, 0, max(1, self.fb_size[0] - left), max(1, self.fb_size[1] - top)

    def render_size(self) -> tuple[int, int]:
        if self.options.render_size:
            return tuple(int(v) for v in self.params.output.size)
        k = max(1, int(self.options.scale))
        _, _, w, h = self.view_rect()
        return max(1, w // k), max(1, h // k)

    def _poll_loader(self) -> None:
        result = self.loader.poll()
        if result is None:
            return
        if result.cancelled:
            if self.loader.busy is None:         # not replaced by a newer request
                self.say(f"load of {Path(result.path).name} cancelled; the model stays", 4.0)
            return
        if not result.ok:
            self.show_error(result.error)
            self.follow.refused(result.path, result)   # watch it: a fixed file loads
            return
        try:
            self.pipeline.set_scene(result.scene)  # the GPU upload, on the render thread
        except Exception as e:  # noqa: BLE001 - the window stays up and says why
            traceback.print_exc()
            self.show_error(error_line(result.path, e))
            return
        same = result.path == self.model           # a reload (watch): the clock goes on
        self.apply(model=result.path)
        reset_player(self.player, result.scene, self.options.clip, keep_time=same)
        self.follow.loaded(result.path, result.scene)
        tris = getattr(result.scene, "triangle_count", 0)
        self.apply(model_info=f"{Path(result.path).name}: {tris:,} triangles", error=None)
        note = ""
        if self.software and self.params.lighting.resolution == "block":
            note = ("; software renderer: the block-resolution fast path is on "
                    "(lighting > resolution = full for the paper's full-resolution chain)")
        self.say(f"loaded {result.path} ({tris:,} triangles, {result.seconds:.2f} s){note}",
                 8.0 if note else 4.0)
        for w in getattr(result.scene, "warnings", []) or []:
            print(f"pixelview: warning: {w}", flush=True)
        for e in getattr(result.scene, "errors", []) or []:
            self.show_error(e)          # the model is loaded; the banner says what was not
        self._check_coverage = True    # the first frame of the new model: is anything seen?

    def render(self, target: moderngl.Framebuffer, dt: float) -> None:
        """Render the chain and the UI into ``target`` (sized ``fb_size``)."""
        self.stats.tick()
        self.follow.tick(self)
        self._poll_loader()
        size = self.render_size()
        if tuple(self.params.output.size) != size:
            self.apply(params=self.params.set("output", size=size))
        self.player.advance(dt)
        self.player.apply(self.pipeline)       # the pose: joint / weight textures only
        try:
            # per-pass times (CPU wall around ctx.finish()) only while the overlay shows them;
            # the linear radiance and the sub-pixel offsets are kept only when shown
            keep = (self.stage,) if self.stage in KEEPABLE else ()
            self.frame = self.pipeline.render(     # motion: from the pose and camera drawn last
                self.params, RenderRequest(keep=keep, timing=self._timed_frame(),
                                           present=self.present, lod_wait=False,
                                           motion=self.stage == "motion",
                                           previous_pose=self._drawn[0],
                                           previous_camera=self._drawn[1]))
            self._drawn = (self.pipeline.pose, self.params.camera)
            if self.frame.timings:
                self.pass_times = dict(self.frame.timings)
        except PixelviewError as e:
            self.frame = None
            self.show_error(str(e))
        target.use()
        target.viewport = (0, 0) + self.fb_size
        target.clear(*CLEAR, 1.0)
        if self.frame is not None:
            if self._check_coverage:
                self._check_coverage = False
                self._warn_if_empty()
            self.apply(draw_stage(self, target))
        self._run_pending()
        self._ui(dt)
        self.renderer.render(imgui.get_draw_data(), target)

    def _warn_if_empty(self) -> None:
        """A banner (and a warning line) when the new model's first frame is all background."""
        scene = getattr(self.pipeline.scene, "scene", None)
        text = empty_frame_warning(self.frame, scene)
        if text:
            self.say(f"warning: {text}", 12.0)

    def _timed_frame(self) -> bool:
        """Per-pass times (a ``ctx.finish()`` after every pass, which stops the passes from
        overlapping) in one frame of every ``timing_every`` while the overlay shows them; the
        overlay shows the last measured ones."""
        every = max(1, int(self.timing_every))
        return self.show_overlay and (self.stats.frames % every == 1 % every
                                      or not self.pass_times)

    def stage_names(self) -> tuple:
        """The chain's stages, plus the optional ones this frame ran (geometry outlines,
        dither anchors), in chain order."""
        # motion vectors are offered where something moves (a model with clips)
        return self.pipeline.stage_names_of(self.frame, ("motion",) if self.player.names else ())

    def _run_pending(self) -> None:
        """The deferred actions asked for since the last frame, in the registry's order."""
        pending, self._pending = self._pending, set()
        for a in actions.ACTIONS:
            if a.name in pending:
                self.apply(a.run(self))

    def _ui(self, dt: float) -> None:
        io = imgui.get_io()
        io.delta_time = max(dt, 1e-4)
        imgui.new_frame()
        self._route_pointer()
        self._pick()
        top, asked = ui.menu_bar(self)
        self.menu_height = top
        self.apply(asked)
        if self.show_panel:
            self.panel.watch = self.follow.enabled
            scene = self.pipeline.scene
            result = self.panel.draw(self.params, self.stage, self.stage_names(),
                                     top=top, height=self.window_size[1] - top,
                                     editable_size=bool(self.options.render_size),
                                     items=scene.scene.items if scene is not None else ())
            self.apply(params=result.params, stage=result.stage)
            for a in result.actions:
                self.do(a)
        if self.show_overlay:
            draw_overlay(self.stats, self.frame, self.window_size, self.gpu.tracker.bytes,
                         timings=self.pass_times,
                         top=top)
        self.apply(show_help=draw_help(self.show_help))
        picked = self.browser.draw()
        if picked is not None:
            purpose, path = picked
            if purpose == "model":
                self.open(path)
            elif self.browser.save:
                self.apply(exports.save_preset(self, path))
            else:
                self.load_preset(path)
        self.player.draw(0.0, self.window_size[1], PANEL_WIDTH)
        self.apply(ui.banners(self, left=PANEL_WIDTH if self.show_panel else 0))
        imgui.render()

    # -- state for tests and logs ---------------------------------------------------------
    def state(self) -> dict:
        """What the tests and the --state-file read (``state.snapshot``)."""
        return snapshot(self)

    def release(self) -> None:
        self.follow.close()
        self.loader.close()
        self.renderer.release()
        self.blit.release()
        implot.destroy_context(self.implot_ctx)
        imgui.destroy_context(self.imgui_ctx)


def _read_only(name: str) -> property:
    return property(lambda core: getattr(core.view, name),
                    doc=f"``view.{name}``, read-only: ``ViewerCore.apply`` changes it")


for _name in FIELDS:      # core.params, core.stage, ...: views of the one state
    setattr(ViewerCore, _name, _read_only(_name))
