"""The help sheet (H): the key bindings of the action registry (viewer/actions.py) and the mouse
controls, so the sheet cannot drift from what the keys do."""

from __future__ import annotations

from dataclasses import dataclass

from imgui_bundle import imgui

from .actions import ACTIONS, key_label


@dataclass(frozen=True)
class Shortcut:
    key: str           # pyglet key name (pyglet.window.key.symbol_string)
    action: str        # the action of viewer/actions.py it runs
    doc: str
    ctrl: bool = False
    shift: bool = False
    label: str = ""


#: the key bindings of the action registry, in its order (what the help sheet lists)
SHORTCUTS = tuple(Shortcut(a.key, a.name, a.doc, a.ctrl, a.shift, key_label(a))
                  for a in ACTIONS if a.key is not None)

MOUSE = (
    ("left drag", "orbit (yaw, pitch)"),
    ("right / middle drag", "pan"),
    ("wheel", "zoom (camera distance)"),
    ("drop a file", "load a model (.json / .png: a preset)"),
)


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
