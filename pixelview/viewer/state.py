"""The viewer's state in one place (issue 25 item 4): ``ViewerOptions`` (how the viewer was
started: fixed for its life) and ``ViewerState`` (everything the user changes and the viewer
shows: the parameters, the stage on screen, what is shown, the banners, what was saved last).

``ViewerState`` is frozen and only ``ViewerCore`` replaces it (``core.apply(**changes)``): the
actions, panels, menus and banners return what the user asked for and the core applies it, so
nothing outside the core writes its fields (they read ``core.params``, ``core.stage``, ...,
read-only views of ``core.view``). This module imports no window code.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..params import ChainParams
from .system import rss_bytes

STATE_EVERY = 5  # frames between two writes of --state-file

#: the overlay's per-pass times are measured in one frame of this many (docs/viewer.md)
TIMING_EVERY = 10


@dataclass
class ViewerOptions:
    model: str | None = None
    screenshot_dir: str = "screenshots"
    render_size: tuple[int, int] | None = None  # None: follow the window
    scale: int = 1                              # window pixels per render pixel (follow mode)
    window_size: tuple[int, int] = (1280, 720)
    state_file: str | None = None
    frames: int = 0                             # quit after this many frames (0: never)
    max_fps: float = 60.0
    params: ChainParams | None = None
    open_default: bool = True                   # open the bundled scene when no model is given
    fast_on_software: bool = False              # start on the fast path on a software renderer
    lod_on_software: bool = False               # and with levels of detail ('auto') there
    watch: bool = False                         # reload the model when its files change
    clip: str | None = None                     # the animation clip to start (name or index)
    limits: object = None                       # scene.limits.LoadLimits of every load (None:
                                                # the defaults)


@dataclass(frozen=True)
class ViewerState:
    """What the user changes and the viewer shows; replaced whole by ``ViewerCore.apply``."""

    params: ChainParams
    stage: str = "final"                    # the stage on screen
    range_stage: str = "final"              # the stage whose natural range the panel holds
    show_panel: bool = True
    show_overlay: bool = True
    show_help: bool = False
    quit_requested: bool = False
    fullscreen_requested: bool = False
    # the window shows the block image with one nearest-neighbour draw (no W x H upscale
    # pass); a screenshot reads the block image and upscales it on the CPU
    present: str = "blocks"
    timing_every: int = TIMING_EVERY
    model: str | None = None                # the model shown (its path)
    model_info: str = ""
    error: str | None = None                # the error banner
    message: tuple[str, float] | None = None   # the info banner: (text, shown until)
    last_screenshot: str | None = None
    last_sprites: str | None = None
    last_sprite_files: tuple[str, ...] = ()

    def replace(self, **changes) -> "ViewerState":
        return dataclasses.replace(self, **changes)


FIELDS = tuple(f.name for f in dataclasses.fields(ViewerState))


def snapshot(core) -> dict:
    """The viewer's state for tests and logs (``ViewerCore.state``, ``--state-file``)."""
    return {
        "frames": core.stats.frames, "fps": core.stats.fps, "params": core.params.to_dict(),
        "stage": core.stage, "model": core.model, "model_info": core.model_info,
        "loading": core.loader.busy, "error": core.error,
        "message": core.message[0] if core.message else None,
        "last_screenshot": core.last_screenshot, "last_sprites": core.last_sprites,
        "window_size": list(core.window_size),
        "framebuffer_size": list(core.fb_size),
        "render_size": list(core.frame.size) if core.frame else None,
        "gpu_bytes": core.gpu.tracker.bytes, "gpu_objects": core.gpu.tracker.count,
        "rss": rss_bytes(), "watch": core.follow.state(),
        "selected_object": core.panel.objects.selected,
        "animation": core.player.state(),
        "imgui_textures": core.renderer.texture_count,
        "show_help": core.show_help, "dialog": core.browser.purpose,
        "view_rect": list(core.view_rect()), "menu_height": core.menu_height,
        "widgets": {k: list(v) for k, v in core.panel.rects.items()},
        "dialog_widgets": {k: list(v) for k, v in core.browser.rects.items()},
    }
