"""Runs inside Blender with its window (on the tests' Xvfb display), driven by
tests/test_blender_addon.py: the add-on installed from its zip, the test scene built
(tests/blender_driver.py), the sidebar opened on the add-on's panels, the window drawn and a
screenshot written. Blender 3.4 cannot choose a sidebar tab from Python, so the panels are
registered again under the first tab ('Item'). Each panel's draw is wrapped to record that it
ran to its end; ``PVRESULT {json}`` says which did, then Blender quits.

    blender --factory-startup --python THIS -- JOB.json     (JOB: zip, screenshot)
"""

from __future__ import annotations

import json
import os
import sys
import tempfile

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_driver as driver     # noqa: E402 - beside this file, not a package

JOB = json.load(open(driver.job_file()))
DRAWN: set[str] = set()


def quitting_on_error(fn):
    def run():
        try:
            return fn()
        except BaseException:
            import traceback
            traceback.print_exc()
            bpy.ops.wm.quit_blender()
            return None
    return run


def wrap(cls):
    draw = cls.draw

    def recorded(self, context):
        draw(self, context)
        DRAWN.add(cls.__name__)
    cls.draw = recorded


def setup() -> None:
    bpy.context.preferences.view.show_splash = False
    driver.install_addon(JOB)
    driver.build_scene(JOB)
    for o in bpy.context.scene.objects:
        o.select_set(o.name in ("Rig", "Body"))
    bpy.context.view_layer.objects.active = bpy.data.objects["Body"]
    from pixelview_addon import panel

    for c in panel.CLASSES:
        bpy.utils.unregister_class(c)
        c.bl_category = "Item"
        wrap(c)
        bpy.utils.register_class(c)


@quitting_on_error
def show() -> None:
    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            for sp in area.spaces:
                if sp.type == "VIEW_3D":
                    sp.show_region_ui = True
    bpy.ops.wm.redraw_timer(type="DRAW_WIN_SWAP", iterations=1)
    bpy.app.timers.register(shoot, first_interval=0.5)


def view3d_override() -> dict:
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return dict(window=win, screen=win.screen, area=area, region=region)


@quitting_on_error
def shoot() -> None:
    bpy.ops.wm.redraw_timer(type="DRAW_WIN_SWAP", iterations=1)
    bpy.ops.screen.screenshot(filepath=JOB["screenshot"])
    driver.emit(case="gui", drawn=sorted(DRAWN))
    s = bpy.context.scene.pixelview
    for k, v in JOB["bake"].items():
        setattr(s, k, set(v) if k == "formats" else v)
    s.last_command = ""
    with bpy.context.temp_override(**view3d_override()):
        # the button's way: invoke, modal while pixelview runs (the progress bar)
        started = bpy.ops.pixelview.bake("INVOKE_DEFAULT")
    STATE.update(started=sorted(started), polls=0)     # its temporary folder exists now
    bpy.app.timers.register(wait_for_bake, first_interval=0.5)


STATE: dict = {}


def bakes_running() -> bool:
    return any(n.startswith("pixelview-bake-") for n in os.listdir(tempfile.gettempdir()))


@quitting_on_error
def wait_for_bake():
    s = bpy.context.scene.pixelview
    STATE["polls"] += 1
    if bakes_running() and STATE["polls"] < 1000:     # 500 s at most
        return 0.5
    if "command" not in STATE:      # the good bake ended: now one that pixelview refuses
        STATE["command"] = s.last_command
        s.palette = "no-such-palette"
        with bpy.context.temp_override(**view3d_override()):
            STATE["started_bad"] = sorted(bpy.ops.pixelview.bake("INVOKE_DEFAULT"))
        return 0.5
    try:
        driver.emit(case="modal", reports=reports(), **STATE)
    finally:
        bpy.ops.wm.quit_blender()
    return None


def reports() -> list[str]:
    """The lines of Blender's report area (the Info editor's reports, copied)."""
    o = view3d_override()
    o["area"].type = "INFO"
    o["region"] = next(r for r in o["area"].regions if r.type == "WINDOW")
    with bpy.context.temp_override(**o):
        bpy.ops.info.select_all(action="SELECT")
        bpy.ops.info.report_copy()
    return bpy.context.window_manager.clipboard.splitlines()


setup()
bpy.app.timers.register(show, first_interval=1.0)
