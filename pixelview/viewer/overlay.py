"""The statistics overlay: FPS, frame time, time per pass, triangles, lights, resolution, GPU
memory, and a frame-time plot (implot).

Per-pass times come from ``Frame.timings``: CPU wall time around ``ctx.finish()``, not GPU timer
queries (llvmpipe's are not real GPU times), and labelled so on screen.
"""

from __future__ import annotations

import collections
import time

import numpy as np
from imgui_bundle import imgui, implot

HISTORY = 240
WIDTH = 300
TIMING_LABEL = "time per pass, ms\n(CPU wall time around ctx.finish())"


class FrameStats:
    """Frame times of the last ``HISTORY`` frames (seconds, wall clock between frames)."""

    def __init__(self) -> None:
        self.times: collections.deque = collections.deque(maxlen=HISTORY)
        self._last: float | None = None
        self.frames = 0

    def tick(self, now: float | None = None) -> float:
        now = time.perf_counter() if now is None else now
        dt = 0.0 if self._last is None else now - self._last
        self._last = now
        self.frames += 1
        if dt > 0.0:
            self.times.append(dt)
        return dt

    @property
    def frame_ms(self) -> float:
        return 1e3 * float(np.mean(self.times)) if self.times else 0.0

    @property
    def fps(self) -> float:
        return 1e3 / self.frame_ms if self.frame_ms > 0 else 0.0


def draw_overlay(stats: FrameStats, frame, window_size, gpu_bytes: int, *, top: float,
                 timings: dict | None = None) -> None:
    """``timings``: the per-pass times to show (the last frame that measured them; default:
    ``frame.timings``)."""
    timings = frame.timings if timings is None and frame is not None else (timings or {})
    vp = imgui.get_main_viewport()
    imgui.set_next_window_pos((vp.size.x - WIDTH - 8, top + 8), imgui.Cond_.always)
    imgui.set_next_window_size((WIDTH, 0), imgui.Cond_.always)
    imgui.set_next_window_bg_alpha(0.75)
    flags = (imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize
             | imgui.WindowFlags_.no_collapse | imgui.WindowFlags_.no_focus_on_appearing
             | imgui.WindowFlags_.no_saved_settings)
    visible, _ = imgui.begin("Statistics (I)", None, flags)
    if visible:
        imgui.text(f"{stats.fps:6.1f} FPS   {stats.frame_ms:6.2f} ms/frame")
        if frame is not None:
            w, h = frame.size
            imgui.text(f"render {w} x {h}   window {window_size[0]} x {window_size[1]}")
            imgui.text(f"triangles {frame.triangles:,}   lights {frame.lights}")
            drawn = getattr(frame, "triangles_drawn", frame.triangles) or frame.triangles
            if drawn != frame.triangles:
                imgui.text(f"level of detail: {drawn:,} triangles drawn")
        imgui.text(f"GPU memory (tracked) {gpu_bytes / 2**20:.1f} MiB")
        if timings:
            imgui.separator()
            imgui.text(TIMING_LABEL)
            if imgui.begin_table("passes", 2):
                for name, ms in timings.items():
                    imgui.table_next_row()
                    imgui.table_next_column()
                    imgui.text(name)
                    imgui.table_next_column()
                    imgui.text(f"{ms:8.3f}")
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text("sum")
                imgui.table_next_column()
                imgui.text(f"{sum(timings.values()):8.3f}")
                imgui.end_table()
        _plot(stats)
    imgui.end()


def _plot(stats: FrameStats) -> None:
    if not stats.times:
        return
    ys = np.asarray(stats.times, dtype=np.float64) * 1e3
    top = max(20.0, float(np.percentile(ys, 98)) * 1.25)
    if implot.begin_plot("frame time (ms)", (-1, 120), implot.Flags_.no_legend
                         | implot.Flags_.no_mouse_text | implot.Flags_.no_menus):
        implot.setup_axes("", "", implot.AxisFlags_.no_tick_labels, 0)
        implot.setup_axes_limits(0, HISTORY, 0, top, implot.Cond_.always)
        implot.plot_line("frame ms", ys)
        implot.end_plot()
