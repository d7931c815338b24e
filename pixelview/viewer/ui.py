"""The menu bar and the message banners (errors, where a screenshot went, the load spinner).

Both return what the user asked for (``ViewerState`` fields, viewer/state.py) for the core to
apply; menu items run actions through ``core.do``."""

from __future__ import annotations

import math
import time
from pathlib import Path

from imgui_bundle import imgui

from . import actions

ERROR_BG = (0.55, 0.08, 0.08, 0.92)
INFO_BG = (0.10, 0.30, 0.18, 0.92)


def _item(core, name: str, selected: bool = False, label: str | None = None) -> None:
    """A menu item running action ``name``, its text and shortcut from the registry."""
    a = actions.get(name)
    if imgui.menu_item(label or a.label, actions.key_label(a), selected)[0]:
        core.do(name)


def menu_bar(core) -> tuple[float, dict]:
    """Draw the main menu; returns its height (the panel starts below it) and the state
    changes asked for (a stage picked)."""
    asked: dict = {}
    if not imgui.begin_main_menu_bar():
        return 0.0, asked
    if imgui.begin_menu("File"):
        for name in ("open_model", "load_preset", "save_preset", "screenshot"):
            _item(core, name)
        imgui.separator()
        if imgui.menu_item("Quit", actions.key_label(actions.get("escape")), False)[0]:
            core.do("quit")
        imgui.end_menu()
    if imgui.begin_menu("View"):
        for name, on in (("toggle_panel", core.show_panel), ("toggle_overlay", core.show_overlay),
                         ("toggle_help", core.show_help)):
            _item(core, name, on)
        _item(core, "reset_view")
        if imgui.begin_menu("Stage"):
            for name in core.stage_names():
                if imgui.menu_item(name, "", core.stage == name)[0]:
                    asked["stage"] = name
            imgui.end_menu()
        imgui.end_menu()
    if imgui.menu_item("Help (H)", "", core.show_help)[0]:
        core.do("toggle_help")
    if core.model_info:
        imgui.same_line(imgui.get_window_width() - imgui.calc_text_size(core.model_info).x - 16)
        imgui.text_disabled(core.model_info)
    height = imgui.get_window_height()
    imgui.end_main_menu_bar()
    return height, asked


def _banner(name: str, text: str, bg, x: float, y: float, width: float) -> bool:
    """A one-line banner at (x, y); returns False when its close button was pressed."""
    imgui.set_next_window_pos((x, y), imgui.Cond_.always, (0.0, 1.0))
    imgui.set_next_window_size((width, 0), imgui.Cond_.always)
    imgui.push_style_color(imgui.Col_.window_bg, bg)
    flags = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.no_move
             | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_focus_on_appearing)
    keep = True
    if imgui.begin(name, None, flags)[0]:
        imgui.text_wrapped(text)
        imgui.same_line()
        if imgui.small_button(f"x##{name}"):
            keep = False
    imgui.end()
    imgui.pop_style_color()
    return keep


def _spinner(label: str) -> None:
    draw = imgui.get_window_draw_list()
    p = imgui.get_cursor_screen_pos()
    r, t = 8.0, time.perf_counter()
    for i in range(8):
        a = t * 6.0 - i * math.pi / 4
        alpha = 1.0 - i / 8.0
        col = imgui.get_color_u32((1.0, 1.0, 1.0, alpha))
        draw.add_circle_filled((p.x + r + math.cos(a) * r, p.y + r + math.sin(a) * r), 2.2, col)
    imgui.dummy((2 * r + 4, 2 * r))
    imgui.same_line()
    imgui.text(label)


def banners(core, left: float) -> dict:
    """The error and info banners and the load spinner; returns the banners closed."""
    asked: dict = {}
    w, h = core.window_size
    y = h - 8.0
    width = max(200.0, w - left - 16.0)
    if core.error:
        if not _banner("##error", f"Error: {core.error}", ERROR_BG, left + 8, y, width):
            asked["error"] = None
        y -= 44
    if core.message is not None:
        text, until = core.message
        if time.perf_counter() > until or not _banner("##info", text, INFO_BG, left + 8, y,
                                                      width):
            asked["message"] = None
    busy = core.loader.busy
    if busy:
        imgui.set_next_window_pos((left + (w - left) * 0.5, 60), imgui.Cond_.always, (0.5, 0.0))
        flags = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
                 | imgui.WindowFlags_.no_saved_settings)
        if imgui.begin("##loading", None, flags)[0]:
            step = core.loader.progress
            _spinner(f"loading {Path(busy).name}: {step or 'starting'}  "
                     f"{core.loader.elapsed:.1f} s")
            imgui.same_line()
            if imgui.small_button("Cancel##load"):
                core.loader.cancel()
        imgui.end()
    return asked
