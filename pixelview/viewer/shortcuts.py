"""Keyboard shortcuts and the mouse controls: one table, read by the key handler and by the
on-screen help sheet (H), so the sheet cannot drift from what the keys do."""

from __future__ import annotations

from dataclasses import dataclass

from imgui_bundle import imgui


@dataclass(frozen=True)
class Shortcut:
    key: str           # pyglet key name (pyglet.window.key.symbol_string)
    action: str        # what ViewerCore.do() runs
    doc: str
    ctrl: bool = False
    shift: bool = False

    @property
    def label(self) -> str:
        names = {"EQUAL": "=", "MINUS": "-", "ESCAPE": "Esc", "SPACE": "Space", "PERIOD": ".",
                 "COMMA": ","}
        return ("Ctrl+" if self.ctrl else "") + ("Shift+" if self.shift else "") + \
            names.get(self.key, self.key)


SHORTCUTS = (
    Shortcut("H", "toggle_help", "show / hide this help sheet"),
    Shortcut("R", "reset_view", "reset the camera to the default view"),
    Shortcut("F12", "screenshot", "screenshot: final image + parameters as PNG"),
    Shortcut("O", "open_model", "open a model file", ctrl=True),
    Shortcut("S", "save_preset", "save the parameters as a JSON preset", ctrl=True),
    Shortcut("L", "load_preset", "load a preset (.json or a screenshot .png)", ctrl=True),
    Shortcut("P", "toggle_panel", "show / hide the parameter panel"),
    Shortcut("I", "toggle_overlay", "show / hide the statistics overlay"),
    Shortcut("V", "next_stage", "show the next stage of the chain"),
    Shortcut("V", "prev_stage", "show the previous stage", shift=True),
    Shortcut("EQUAL", "pixel_size_up", "PixelSize + 1"),
    Shortcut("MINUS", "pixel_size_down", "PixelSize - 1"),
    Shortcut("L", "lights_up", "one light more"),
    Shortcut("L", "lights_down", "one light fewer", shift=True),
    Shortcut("D", "defaults", "reset every parameter to its default", ctrl=True),
    Shortcut("SPACE", "toggle_play", "play / pause the animation clip"),
    Shortcut("PERIOD", "step_forward", "animation: one frame (1/30 s) forward"),
    Shortcut("COMMA", "step_back", "animation: one frame (1/30 s) back"),
    Shortcut("F11", "fullscreen", "toggle full screen"),
    Shortcut("ESCAPE", "escape", "close the open dialog or sheet; else quit"),
)

MOUSE = (
    ("left drag", "orbit (yaw, pitch)"),
    ("right / middle drag", "pan"),
    ("wheel", "zoom (camera distance)"),
    ("drop a file", "load a model (.json / .png: a preset)"),
)


def find(key: str, ctrl: bool, shift: bool) -> Shortcut | None:
    for s in SHORTCUTS:
        if s.key == key and s.ctrl == ctrl and s.shift == shift:
            return s
    return None


def draw_help(open_: bool) -> bool:
    """The help sheet; returns whether it stays open."""
    if not open_:
        return False
    vp = imgui.get_main_viewport()
    imgui.set_next_window_pos((vp.size.x * 0.5, vp.size.y * 0.5), imgui.Cond_.always, (0.5, 0.5))
    imgui.set_next_window_bg_alpha(0.92)
    flags = imgui.WindowFlags_.always_auto_resize | imgui.WindowFlags_.no_collapse
    visible, keep = imgui.begin("Keyboard and mouse (H)", True, flags)
    if visible:
        if imgui.begin_table("keys", 2, imgui.TableFlags_.row_bg):
            for s in SHORTCUTS:
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text(s.label)
                imgui.table_next_column()
                imgui.text(s.doc)
            for what, doc in MOUSE:
                imgui.table_next_row()
                imgui.table_next_column()
                imgui.text(what)
                imgui.table_next_column()
                imgui.text(doc)
            imgui.end_table()
    imgui.end()
    return bool(keep)
