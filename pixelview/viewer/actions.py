"""Every viewer action in one registry: name, menu label, help line, shortcut and what it does.

The menu bar (ui.py), the key handler and the help sheet (shortcuts.py) and the panel's buttons
(panel.py) all read ``ACTIONS``; ``ViewerCore.do(name)`` runs one, and a name that is not here
is an error, not a silent no-op. A ``deferred`` action runs after the next chain render, so that
what it saves (a screenshot, a palette, a sprite sheet) and the parameters agree.

An action reads the core and returns what the user asked for: a dict of ``ViewerState`` fields
(viewer/state.py) that the core applies (``ViewerCore.apply``), or None; it writes none of
the core's fields itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..params import ChainParams
from . import camera_control as cam_ctl
from . import exports
from .file_browser import MODEL_EXTENSIONS, PRESET_EXTENSIONS


@dataclass(frozen=True)
class Action:
    name: str
    label: str                 # menu item text
    doc: str                   # the help sheet's line
    run: Callable              # run(core) -> the state changes asked for (a dict) or None
    key: str | None = None     # pyglet key name (pyglet.window.key.symbol_string)
    ctrl: bool = False
    shift: bool = False
    button: str | None = None  # the panel button's text, where the panel has one
    deferred: bool = False


def _toggle(attr: str) -> Callable:
    return lambda core: {attr: not getattr(core, attr)}


def _set(attr: str, value) -> Callable:
    return lambda core: {attr: value}


def _defaults(core) -> dict:
    return {"params": ChainParams().set("output", size=core.params.output.size)}


def stepped(params: ChainParams, stage: str, name: str, delta: int) -> ChainParams:
    """``params`` with one step of an integer parameter, kept inside the schema's lo..hi."""
    group = getattr(params, stage)
    m = next(f for f in group.fields() if f.name == name).metadata
    return params.set(stage, **{name: min(m["hi"], max(m["lo"], getattr(group, name) + delta))})


def _step(stage: str, name: str, delta: int) -> Callable:
    return lambda core: {"params": stepped(core.params, stage, name, delta)}


def _camera(move: Callable) -> Callable:
    return lambda core: {"params": core.params.replace(camera=move(core.params.camera))}


def _escape(core) -> dict | None:
    if core.browser.is_open:
        core.browser.close()
    elif core.show_help:
        return {"show_help": False}
    elif core.loader.busy:
        core.loader.cancel()          # a load in progress: Esc stops it, the model stays
    else:
        return {"quit_requested": True}
    return None


def _watch(core) -> None:
    core.follow.set_enabled(not core.follow.enabled)
    core.say("watching the model's files" if core.follow.enabled else "watch off", 3.0)


ACTIONS: tuple[Action, ...] = (
    # the order of the help sheet
    Action("toggle_help", "Help sheet", "show / hide this help sheet", _toggle("show_help"),
           key="H"),
    Action("reset_view", "Reset view", "reset the camera to the default view",
           _camera(cam_ctl.reset), key="R",
           button="Reset view (R)"),
    Action("screenshot", "Screenshot", "screenshot: final image + parameters as PNG",
           exports.screenshot, key="F12", button="Screenshot (F12)", deferred=True),
    Action("open_model", "Open model...", "open a model file",
           lambda c: c.browser.open("model", MODEL_EXTENSIONS), key="O", ctrl=True),
    Action("save_preset", "Save preset...", "save the parameters as a JSON preset",
           lambda c: c.browser.open("preset", (".json",), save=True, name="preset.json"),
           key="S", ctrl=True),
    Action("load_preset", "Load preset...", "load a preset (.json or a screenshot .png)",
           lambda c: c.browser.open("preset", PRESET_EXTENSIONS), key="L", ctrl=True,
           button="Browse..."),
    Action("toggle_panel", "Parameter panel", "show / hide the parameter panel",
           _toggle("show_panel"), key="P"),
    Action("toggle_overlay", "Statistics", "show / hide the statistics overlay",
           _toggle("show_overlay"), key="I"),
    Action("next_stage", "Next stage", "show the next stage of the chain",
           lambda c: {"stage": c.next_stage(1)}, key="V"),
    Action("prev_stage", "Previous stage", "show the previous stage",
           lambda c: {"stage": c.next_stage(-1)}, key="V", shift=True),
    Action("pixel_size_up", "PixelSize + 1", "PixelSize + 1",
           _step("pixelate", "pixel_size", 1), key="EQUAL"),
    Action("pixel_size_down", "PixelSize - 1", "PixelSize - 1",
           _step("pixelate", "pixel_size", -1), key="MINUS"),
    Action("lights_up", "One light more", "one light more",
           _step("lighting", "lights", 1), key="L"),
    Action("lights_down", "One light fewer", "one light fewer",
           _step("lighting", "lights", -1), key="L", shift=True),
    Action("defaults", "Reset all to defaults", "reset every parameter to its default",
           _defaults, key="D", ctrl=True, button="Reset all to defaults"),
    Action("toggle_play", "Play / pause", "play / pause the animation clip",
           lambda c: c.player.toggle(), key="SPACE"),
    Action("step_forward", "Frame forward", "animation: one frame (1/30 s) forward",
           lambda c: c.player.step(1), key="PERIOD"),
    Action("step_back", "Frame back", "animation: one frame (1/30 s) back",
           lambda c: c.player.step(-1), key="COMMA"),
    Action("fullscreen", "Full screen", "toggle full screen",
           _set("fullscreen_requested", True), key="F11"),
    Action("escape", "Close", "close the open dialog or sheet, or cancel a load; else quit",
           _escape, key="ESCAPE"),
    # without a key
    Action("quit", "Quit", "quit", _set("quit_requested", True)),
    Action("toggle_watch", "Watch the model", "reload the model when its files change",
           _watch),
    Action("save_preset_path", "Save preset", "save the parameters to the panel's path",
           lambda c: exports.save_preset(c, c.panel.preset_path), button="Save preset",
           deferred=True),
    Action("load_preset_path", "Load preset", "load the preset at the panel's path",
           lambda c: exports.load_preset(c, c.panel.preset_path), button="Load preset",
           deferred=True),
    Action("freeze_palette", "Palette from frame", "fit a palette to this frame and use it",
           exports.freeze_palette, button="Palette from frame", deferred=True),
    Action("export_sprites", "Export sprite sheet", "a sprite sheet of the model",
           exports.export_sprites, button="Export sprite sheet", deferred=True),
)

BY_NAME = {a.name: a for a in ACTIONS}
assert len(BY_NAME) == len(ACTIONS), "two actions share a name"


def get(name: str) -> Action:
    try:
        return BY_NAME[name]
    except KeyError:
        raise ValueError(f"unknown viewer action {name!r}") from None


def button(name: str) -> str:
    """The panel button text of action ``name``."""
    a = get(name)
    return a.button or a.label


def find(key: str, ctrl: bool, shift: bool) -> Action | None:
    """The action bound to a key (with its modifiers), if any."""
    for a in ACTIONS:
        if a.key == key and a.ctrl == ctrl and a.shift == shift:
            return a
    return None


def key_label(a: Action) -> str:
    """The shortcut as the help sheet and the menu show it ('' without one)."""
    if a.key is None:
        return ""
    names = {"EQUAL": "=", "MINUS": "-", "ESCAPE": "Esc", "SPACE": "Space", "PERIOD": ".",
             "COMMA": ","}
    return ("Ctrl+" if a.ctrl else "") + ("Shift+" if a.shift else "") + \
        names.get(a.key, a.key)
