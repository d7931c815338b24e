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

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_driver as driver     # noqa: E402 - beside this file, not a package

JOB = json.load(open(driver.job_file()))
DRAWN: set[str] = set()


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


def show() -> None:
    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            for sp in area.spaces:
                if sp.type == "VIEW_3D":
                    sp.show_region_ui = True
    bpy.ops.wm.redraw_timer(type="DRAW_WIN_SWAP", iterations=1)
    bpy.app.timers.register(shoot, first_interval=0.5)


def shoot() -> None:
    bpy.ops.wm.redraw_timer(type="DRAW_WIN_SWAP", iterations=1)
    bpy.ops.screen.screenshot(filepath=JOB["screenshot"])
    driver.emit(case="gui", drawn=sorted(DRAWN))
    bpy.ops.wm.quit_blender()


setup()
bpy.app.timers.register(show, first_interval=1.0)
