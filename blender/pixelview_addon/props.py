"""The add-on's settings: the preference (where the pixelview executable is) and the scene's
bake settings (saved in the .blend). The per-object settings are no property of the add-on's:
they are the object's own ``pixelview`` custom property (ops.ObjectSettings writes it), which
the glTF exporter carries to the node's ``extras``."""

from __future__ import annotations

import shlex

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty)

from .command import FORMATS, STYLES, BakeError, BakeSettings

ADDON = __package__


class PixelviewPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    executable: StringProperty(
        name="pixelview executable", subtype="FILE_PATH", default="",
        description="The pixelview command (empty: 'pixelview' found on PATH)")

    def draw(self, context):
        self.layout.prop(self, "executable")


def preferences(context) -> PixelviewPreferences | None:
    addon = context.preferences.addons.get(ADDON)
    return addon.preferences if addon is not None else None


class PixelviewSceneSettings(bpy.types.PropertyGroup):
    style: EnumProperty(name="Style", default="DEFAULT",
                        items=[("DEFAULT", "default", "pixelview's sprite style (clean), or "
                                "none with a preset")]
                        + [(n, n, f"pixelview's '{n}' style (docs/lines.md)") for n in STYLES])
    preset: StringProperty(name="Preset", subtype="FILE_PATH", default="",
                           description="A pixelview preset (.json) or a pixelview PNG: the "
                           "parameters the style and the settings below go over")
    palette: StringProperty(name="Palette", default="",
                            description="A built-in palette (pico8, gameboy, nes, ...), a .hex "
                            "/ .gpl file, or 'auto' (empty: the style's)")
    pixel_size: IntProperty(name="Pixel size", default=0, min=0, max=64,
                            description="Screen pixels per sprite pixel in the chain "
                            "(0: the style's)")
    directions: IntProperty(name="Directions", default=8, min=1, max=64)
    size: IntProperty(name="Size", default=64, min=4, max=1024,
                      description="Sprite edge in sprite pixels")
    fps: FloatProperty(name="FPS", default=12.0, min=0.0, max=240.0,
                       description="Frames per second of the clips (0: pixelview's 'frames' "
                       "evenly over each clip)")
    in_place: BoolProperty(name="In place", default=False,
                           description="Root motion removed: the character walks on the spot")
    trim: BoolProperty(name="Trim", default=False,
                       description="Cut every frame to its opaque pixels")
    output_folder: StringProperty(name="Folder", subtype="DIR_PATH", default="//sprites/")
    sheet_name: StringProperty(name="Name", default="",
                               description="The sheet's file name without extension (empty: "
                               "the active object's name)")
    formats: EnumProperty(name="Formats", options={"ENUM_FLAG"}, default={"png"},
                          items=[(f, f, f"write the {f} files (docs/sprites.md)")
                                 for f in FORMATS])
    extra_args: StringProperty(name="More options", default="",
                               description="Any other 'pixelview sprites' options, as on its "
                               "command line (e.g. --outline-mode geometry)")
    keep_export: BoolProperty(name="Keep the .glb", default=False,
                              description="Copy the exported glTF beside the sheet")
    live_interval: FloatProperty(name="Every (s)", default=0.0, min=0.0, max=60.0,
                                 description="Live preview: also export on a timer when the "
                                 "scene changed (0: on each save only)")
    last_command: StringProperty(name="Last command", default="", options={"SKIP_SAVE"},
                                 description="The pixelview command line of the last bake "
                                 "(JSON)")


def bake_settings(s: PixelviewSceneSettings, clips: list[str]) -> BakeSettings:
    """The panel's settings as plain values. Raises BakeError."""
    try:
        extra = shlex.split(s.extra_args)
    except ValueError as e:
        raise BakeError(f"More options: {e}") from None
    return BakeSettings(directions=s.directions, size=s.size, fps=s.fps, clips=clips,
                        formats=[f for f in FORMATS if f in s.formats],
                        style="" if s.style == "DEFAULT" else s.style,
                        preset=bpy.path.abspath(s.preset) if s.preset.strip() else "",
                        palette=s.palette, pixel_size=s.pixel_size, in_place=s.in_place,
                        trim=s.trim, extra=extra)


CLASSES = (PixelviewPreferences, PixelviewSceneSettings)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.pixelview = bpy.props.PointerProperty(type=PixelviewSceneSettings)
    bpy.types.Action.pixelview_bake = BoolProperty(
        name="Bake", default=True, description="Bake this action as a clip")


def unregister():
    del bpy.types.Action.pixelview_bake
    del bpy.types.Scene.pixelview
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
