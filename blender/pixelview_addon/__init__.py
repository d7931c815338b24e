"""pixelview for Blender: bake the selected character into pixel-art sprite sheets with the
installed ``pixelview`` command, or follow the scene in pixelview's viewer (docs/blender.md).

Pure Python. Install the zip (``make blender-addon``) with Edit > Preferences > Add-ons >
Install; the panel is in the 3-D view's sidebar (N), tab 'pixelview'.
"""

bl_info = {
    "name": "pixelview",
    "author": "pixelview",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > pixelview",
    "description": "Pixel-art sprite sheets and a live preview through the pixelview command",
    "category": "Import-Export",
}

if "bpy" in locals():           # Blender's "reload scripts"
    import importlib

    for _m in (command, scene_export, props, ops, live, panel):    # noqa: F821
        importlib.reload(_m)
else:
    from . import command, scene_export, props, ops, live, panel

import bpy

_MODULES = (props, ops, live, panel)


def register():
    props.register()
    for m in _MODULES[1:]:
        for c in m.CLASSES:
            bpy.utils.register_class(c)


def unregister():
    live.stop()
    for m in reversed(_MODULES[1:]):
        for c in reversed(m.CLASSES):
            bpy.utils.unregister_class(c)
    props.unregister()
