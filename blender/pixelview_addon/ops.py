"""The add-on's operators: Bake (export, then ``pixelview sprites``), and the per-object
settings. A bad input ends in one line in Blender's report area before anything is written;
pixelview writes a sheet in all its formats or in none, and the exported file lives in a
temporary folder removed afterwards, so a failed bake leaves nothing behind (an output folder
the bake made is removed again when it failed)."""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import time

import bpy
from bpy.props import BoolProperty, FloatVectorProperty, IntProperty, StringProperty

from . import command, props, scene_export
from .command import OBJECT_DEFAULTS, BakeError


def sheet_name(context, objs) -> str:
    s = context.scene.pixelview
    raw = s.sheet_name.strip() or getattr(context.active_object, "name", "") or objs[0].name
    return re.sub(r"[^A-Za-z0-9._-]", "_", raw).strip(".") or "sheet"


def output_folder(context) -> str:
    folder = context.scene.pixelview.output_folder
    if folder.startswith("//") and not bpy.data.filepath:
        raise BakeError("save the .blend first, or choose an absolute output folder "
                        f"('{folder}' is relative to the .blend)")
    return bpy.path.abspath(folder)


class BakeJob:
    """One bake: checked, exported to a temporary folder, pixelview started."""

    def __init__(self, context):
        pref = props.preferences(context)
        exe = command.find_executable(pref.executable if pref else "")
        objs = scene_export.bake_objects(context)
        clips = scene_export.bake_clips(objs)
        settings = props.bake_settings(context.scene.pixelview, clips)
        self.out_dir, self.made_dir = command.check_output_folder(output_folder(context))
        self.keep = context.scene.pixelview.keep_export
        self.name = sheet_name(context, objs)
        self.tmp = tempfile.mkdtemp(prefix="pixelview-bake-")
        try:
            self.model = os.path.join(self.tmp, self.name + ".glb")
            sheet = str(self.out_dir / (self.name + ".png"))
            self.argv = command.sprites_argv(exe, self.model, sheet, settings)
            scene_export.export_glb(context, objs, self.model)
            self.out = open(os.path.join(self.tmp, "stdout.txt"), "w+")
            self.err = open(os.path.join(self.tmp, "stderr.txt"), "w+")
            self.proc = command.start_to(self.argv, self.out, self.err)
        except BaseException:
            self.cleanup(failed=True)
            raise
        self.started = time.monotonic()

    def finish(self, context) -> str:
        """The report line of a finished run. Raises BakeError when it failed."""
        rc = self.proc.wait()
        self.out.seek(0)
        self.err.seek(0)
        out, err = self.out.read(), self.err.read()
        if rc != 0:
            self.cleanup(failed=True)
            raise BakeError(command.error_line(err, rc))
        files = command.written(out)
        if self.keep:
            shutil.copyfile(self.model, self.out_dir / (self.name + ".glb"))
            files.append(str(self.out_dir / (self.name + ".glb")))
        context.scene.pixelview.last_command = json.dumps(self.argv)
        self.cleanup(failed=False)
        return f"pixelview: {len(files)} files in {self.out_dir}"

    def cancel(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait()
        self.cleanup(failed=True)

    def cleanup(self, failed: bool) -> None:
        for f in (getattr(self, "out", None), getattr(self, "err", None)):
            if f is not None:
                f.close()
        shutil.rmtree(self.tmp, ignore_errors=True)
        if failed and self.made_dir:
            try:
                self.out_dir.rmdir()        # only when empty
            except OSError:
                pass


class PIXELVIEW_OT_bake(bpy.types.Operator):
    """Export the selected objects with their actions and bake pixelview sprite sheets"""

    bl_idname = "pixelview.bake"
    bl_label = "Bake sprites"

    def execute(self, context):        # scripts and blender -b: waits for pixelview
        try:
            job = BakeJob(context)
            self.report({"INFO"}, job.finish(context))
        except BakeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}

    def invoke(self, context, event):  # the button: a progress bar while pixelview runs
        try:
            self.job = BakeJob(context)
        except BakeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        wm.progress_update(10)          # checked and exported: pixelview renders
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def _end(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)

    def modal(self, context, event):
        if event.type == "ESC":
            self.job.cancel()
            self._end(context)
            self.report({"WARNING"}, "pixelview bake cancelled: nothing written")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        if self.job.proc.poll() is None:
            t = time.monotonic() - self.job.started
            # pixelview reports no progress of its own: the bar creeps towards 95 %
            context.window_manager.progress_update(10 + 85 * (1 - 1 / (1 + t / 10)))
            context.workspace.status_text_set(f"pixelview: rendering {self.job.name} "
                                              f"({t:.0f} s, Esc cancels)")
            return {"PASS_THROUGH"}
        self._end(context)
        try:
            self.report({"INFO"}, self.job.finish(context))
        except BakeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}


class PIXELVIEW_OT_object_settings(bpy.types.Operator):
    """pixelview's settings of the active object (its 'pixelview' custom property, exported to
    glTF extras; docs/objects.md)"""

    bl_idname = "pixelview.object_settings"
    bl_label = "pixelview object settings"
    bl_options = {"REGISTER", "UNDO"}

    outline: BoolProperty(name="Outline", default=OBJECT_DEFAULTS["outline"])
    own_outline_color: BoolProperty(name="Own outline colour", default=False)
    outline_color: FloatVectorProperty(name="Outline colour", subtype="COLOR_GAMMA", size=3,
                                       min=0.0, max=1.0, default=(0.0, 0.0, 0.0))
    edges: BoolProperty(name="Edges", default=OBJECT_DEFAULTS["edges"])
    dither: BoolProperty(name="Dither", default=OBJECT_DEFAULTS["dither"])
    toon_bands: IntProperty(name="Toon bands", default=OBJECT_DEFAULTS["toon_bands"], min=-1,
                            max=16, description="-1: the chain's, 0: off, 2..16")
    palette: StringProperty(name="Palette", default=OBJECT_DEFAULTS["palette"])
    outer_lines: BoolProperty(name="Outer lines", default=OBJECT_DEFAULTS["outer_lines"],
                              description="The line stage's outer lines (silhouette)")
    inner_lines: BoolProperty(name="Inner lines", default=OBJECT_DEFAULTS["inner_lines"],
                              description="The line stage's inner lines (creases)")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None

    def invoke(self, context, event):
        cur = object_settings(context.active_object)
        for k, v in cur.items():
            if k == "outline_color":
                self.own_outline_color = len(v) == 3
                if len(v) == 3:
                    self.outline_color = v
            else:
                setattr(self, k, v)
        return context.window_manager.invoke_props_dialog(self)

    def execute(self, context):
        if self.toon_bands == 1:
            self.report({"ERROR"}, "toon bands must be -1 (the chain's), 0 (off) or 2..16")
            return {"CANCELLED"}
        values = {"outline": self.outline, "edges": self.edges, "dither": self.dither,
                  "toon_bands": self.toon_bands, "palette": self.palette.strip(),
                  "outer_lines": self.outer_lines, "inner_lines": self.inner_lines,
                  "outline_color": tuple(round(c, 4) for c in self.outline_color)
                  if self.own_outline_color else ()}
        changed = {k: (list(v) if isinstance(v, tuple) else v) for k, v in values.items()
                   if v != OBJECT_DEFAULTS[k]}
        obj = context.active_object
        if changed:
            obj["pixelview"] = changed
        elif "pixelview" in obj.keys():
            del obj["pixelview"]
        return {"FINISHED"}


def object_settings(obj) -> dict:
    """The object's ``pixelview`` custom property as plain values."""
    raw = obj.get("pixelview") if obj is not None else None
    if raw is None or not hasattr(raw, "to_dict"):
        return {}
    out = {}
    for k, v in raw.to_dict().items():
        if k not in OBJECT_DEFAULTS:
            continue
        d = OBJECT_DEFAULTS[k]
        out[k] = bool(v) if isinstance(d, bool) else tuple(v) if isinstance(d, tuple) else v
    return out


CLASSES = (PIXELVIEW_OT_bake, PIXELVIEW_OT_object_settings)
