"""The sidebar panel of the 3-D view (N panel, tab 'pixelview')."""

from __future__ import annotations

import bpy

from . import live, ops, scene_export


class PIXELVIEW_PT_sprites(bpy.types.Panel):
    bl_label = "pixelview sprites"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "pixelview"

    def draw(self, context):
        s = context.scene.pixelview
        col = self.layout.column()
        box = col.box()
        box.label(text="Style")
        box.prop(s, "style")
        box.prop(s, "preset")
        box.prop(s, "palette")
        box.prop(s, "pixel_size")
        box = col.box()
        box.label(text="Sheet")
        box.prop(s, "directions")
        box.prop(s, "size")
        box.prop(s, "fps")
        row = box.row()
        row.prop(s, "in_place")
        row.prop(s, "trim")
        box.prop(s, "extra_args")
        box = col.box()
        box.label(text="Clips (the file's actions)")
        if not bpy.data.actions:
            box.label(text="no actions: stills")
        for act in bpy.data.actions:
            frames = act.frame_range
            box.prop(act, "pixelview_bake",
                     text=f"{act.name}  ({frames[0]:g}-{frames[1]:g})")
        box = col.box()
        box.label(text="Output")
        box.prop(s, "output_folder")
        box.prop(s, "sheet_name")
        box.label(text="Formats")
        box.grid_flow(columns=3, align=True).prop(s, "formats", expand=True)
        box.prop(s, "keep_export")
        col.operator(ops.PIXELVIEW_OT_bake.bl_idname, icon="RENDER_ANIMATION")
        col.operator(live.PIXELVIEW_OT_live_preview.bl_idname,
                     text="Stop live preview" if live.running() else "Live preview",
                     icon="HIDE_OFF")
        col.prop(s, "live_interval")


class PIXELVIEW_PT_object(bpy.types.Panel):
    bl_label = "pixelview object"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "pixelview"

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def draw(self, context):
        obj = context.active_object
        col = self.layout.column()
        cur = ops.object_settings(obj)
        if not cur:
            col.label(text=f"{obj.name}: as the chain")
        for k, v in cur.items():
            col.label(text=f"{k}: {v}")
        col.operator(ops.PIXELVIEW_OT_object_settings.bl_idname, text="Object settings")


CLASSES = (PIXELVIEW_PT_sprites, PIXELVIEW_PT_object)
