"""The interactive viewer window: a moderngl-window ``WindowConfig`` on the pyglet backend.

pyglet is the backend because it delivers file drops (XDND on X11) to
``on_files_dropped_event``; moderngl-window's glfw backend does not. Every event is forwarded
to ``ViewerCore`` (``core.py``), which holds everything that is not the window.

``run_viewer(options)`` is the entry point; the CLI (``viewer/options.py``) and
``python -m pixelview.viewer [MODEL] [options]`` call it.
"""

from __future__ import annotations

import json
import os
import time
import weakref
from ctypes import byref

import moderngl_window as mglw
from moderngl_window.timers.clock import Timer

from ..errors import PixelviewError
from ..gpu.context import GPU, window_error
from ..chain.pipeline import Pipeline
from ..scene.readers.load import load_scene
from .core import ViewerCore
from .state import STATE_EVERY, ViewerOptions

MGLW_BUTTONS = {1: 0, 2: 1, 3: 2}  # moderngl-window (left, right, middle) -> ImGui numbering


def default_backend():
    """The render chain class and the model loader the viewer uses."""
    return Pipeline, load_scene


class ViewerApp(mglw.WindowConfig):
    """Forwards the window's events to ``ViewerCore`` and writes ``--state-file``."""

    title = "pixelview"
    resizable = True
    gl_version = (3, 3)
    vsync = False

    def __init__(self, ctx, wnd, timer, options: ViewerOptions, backend=None) -> None:
        super().__init__(ctx=ctx, wnd=wnd, timer=timer)
        self.wnd.exit_key = None  # Esc is a shortcut of ours (closes dialogs first)
        self.options = options
        self.gpu = GPU(ctx)
        chain_cls, load_fn = backend or default_backend()
        self.pipeline = chain_cls(self.gpu)
        self.core = ViewerCore(self.gpu, self.pipeline, load_fn, options)
        self.core.resize(self.wnd.size, self.wnd.buffer_size)
        self._released = False

    def on_render(self, time_: float, frame_time: float) -> None:
        core = self.core
        core.render(self.wnd.fbo, frame_time)
        if core.fullscreen_requested:
            core.apply(fullscreen_requested=False)
            self.wnd.fullscreen = not self.wnd.fullscreen
        n = core.stats.frames
        if self.options.state_file and (n % STATE_EVERY == 0 or n < 3):
            write_state(self.options.state_file, core.state())
        if core.quit_requested or (self.options.frames and n >= self.options.frames):
            self.wnd.close()

    def on_resize(self, width: int, height: int) -> None:
        self.core.resize(self.wnd.size, self.wnd.buffer_size)

    def on_mouse_position_event(self, x, y, dx, dy) -> None:
        self.core.mouse_move(x, y)

    def on_mouse_drag_event(self, x, y, dx, dy) -> None:
        self.core.mouse_drag(x, y, dx, dy)

    def on_mouse_press_event(self, x, y, button) -> None:
        if button in MGLW_BUTTONS:
            self.core.mouse_press(x, y, MGLW_BUTTONS[button])

    def on_mouse_release_event(self, x, y, button) -> None:
        if button in MGLW_BUTTONS:
            self.core.mouse_release(x, y, MGLW_BUTTONS[button])

    def on_mouse_scroll_event(self, x_offset, y_offset) -> None:
        self.core.scroll(x_offset, y_offset)

    def on_key_event(self, key, action, modifiers) -> None:
        from pyglet.window import key as pyglet_key  # heavy: pyglet

        name = pyglet_key.symbol_string(key)
        self.core.key(name, action == self.wnd.keys.ACTION_PRESS, bool(modifiers.ctrl),
                      bool(modifiers.shift))

    def on_unicode_char_entered(self, char: str) -> None:
        self.core.text(char)

    def on_files_dropped_event(self, x, y, paths) -> None:
        print(f"pixelview: file drop at {x},{y}: {list(map(str, paths))}", flush=True)
        self.core.drop(paths)

    def release(self) -> None:
        """Free every GPU object explicitly (the window's context goes with the window)."""
        if self._released:
            return
        self._released = True
        self.core.release()
        self.pipeline.release()
        self.gpu.release()


def pump_selection_events(wnd) -> None:
    """Deliver the X11 ``SelectionNotify`` events pyglet's per-window ``dispatch_events`` skips.

    An XDND drop ends with the source's ``SelectionNotify`` (the dropped paths); pyglet handles it
    in its own XDND code (which then dispatches ``on_file_drop``), but only its app event loop
    reads that event type: ``Window.dispatch_events``, which moderngl-window calls, checks the
    window's maskable events and ``ClientMessage`` only, so without this pump a drop never
    completes. Does nothing off X11.
    """
    win = getattr(wnd, "_window", None)
    if win is None or not hasattr(win, "_x_display"):
        return

    from pyglet.libs.x11 import xlib  # heavy: pyglet

    e = xlib.XEvent()
    while xlib.XCheckTypedWindowEvent(win._x_display, win._window, xlib.SelectionNotify,
                                      byref(e)):
        win.dispatch_platform_event(e)


def write_state(path: str, state: dict) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(state, f)
    os.replace(tmp, path)


def run_viewer(options: ViewerOptions, backend=None) -> int:
    """Open the window and run until it closes. ``backend`` = (chain class, load function)
    overrides ``default_backend``. Returns the exit status."""
    try:
        window_cls = mglw.get_local_window_cls("pyglet")
        window = window_cls(title=ViewerApp.title, size=options.window_size, resizable=True,
                            gl_version=ViewerApp.gl_version, vsync=ViewerApp.vsync)
    except Exception as e:  # noqa: BLE001 - no display / no GL: one line, no traceback
        raise window_error(e) from None
    mglw.activate_context(window=window)
    try:
        app = ViewerApp(ctx=window.ctx, wnd=window, timer=Timer(), options=options,
                        backend=backend)
    except PixelviewError:
        window.destroy()
        raise
    window._config = weakref.ref(app)  # as moderngl-window's own runner does
    window.swap_buffers()
    window.set_default_viewport()
    app.timer.start()
    period = 1.0 / options.max_fps if options.max_fps > 0 else 0.0
    try:
        while not window.is_closing:
            t0 = time.perf_counter()
            now, delta = app.timer.next_frame()
            window.use()
            window.render(now, delta)
            if not window.is_closing:
                window.swap_buffers()  # also dispatches the window's events
                pump_selection_events(window)
            spare = period - (time.perf_counter() - t0)
            if spare > 0:
                time.sleep(spare)
    finally:
        if options.state_file:
            write_state(options.state_file, dict(app.core.state(), closed=True))
        app.release()
        window.destroy()
    return 0
