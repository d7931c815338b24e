"""Live preview: the selection exported to one file in a temporary folder, pixelview's viewer
opened on it with ``--watch``, and the file exported again after each save of the .blend (and,
with an interval, on a timer when the scene changed). Each export is written beside the file
and renamed over it, so the viewer's watch sees one whole new file, never half of one."""

from __future__ import annotations

import os
import shutil
import tempfile

import bpy
from bpy.app.handlers import persistent

from . import command, props, scene_export
from .command import BakeError

_live: dict = {}        # the running preview: proc, path, objects, folder, dirty, log


def running() -> bool:
    p = _live.get("proc")
    return p is not None and p.poll() is None


def _export(context=None) -> None:
    context = context or bpy.context
    objs = [bpy.data.objects[n] for n in _live["objects"] if n in bpy.data.objects]
    if not objs:
        raise BakeError("the live preview's objects are gone")
    nxt = _live["path"][:-4] + ".next.glb"
    scene_export.export_glb(context, objs, nxt)
    os.replace(nxt, _live["path"])
    _live["dirty"] = False


def start(context) -> str:
    """Export and open the viewer. Raises BakeError."""
    stop()
    pref = props.preferences(context)
    exe = command.find_executable(pref.executable if pref else "")
    objs = scene_export.bake_objects(context)
    folder = tempfile.mkdtemp(prefix="pixelview-live-")
    _live.update(objects=[o.name for o in objs], folder=folder, dirty=False,
                 path=os.path.join(folder, "live.glb"))
    try:
        _export(context)
        _live["log"] = open(os.path.join(folder, "viewer.log"), "w")
        _live["proc"] = command.start_to(command.viewer_argv(exe, _live["path"]),
                                         _live["log"], _live["log"])
    except BaseException:
        stop()
        raise
    bpy.app.handlers.save_post.append(_on_save)
    bpy.app.handlers.depsgraph_update_post.append(_on_change)
    interval = context.scene.pixelview.live_interval
    if interval > 0:
        _live["interval"] = interval
        bpy.app.timers.register(_on_timer, first_interval=interval)
    return f"pixelview live preview of {_live['path']}"


def stop() -> None:
    """End the viewer and the handlers; remove the temporary folder."""
    for lst, fn in ((bpy.app.handlers.save_post, _on_save),
                    (bpy.app.handlers.depsgraph_update_post, _on_change)):
        while fn in lst:
            lst.remove(fn)
    if bpy.app.timers.is_registered(_on_timer):
        bpy.app.timers.unregister(_on_timer)
    p = _live.pop("proc", None)
    if p is not None and p.poll() is None:
        p.terminate()
        try:
            p.wait(timeout=5)
        except Exception:       # noqa: BLE001 - a viewer that does not end: killed
            p.kill()
    log = _live.pop("log", None)
    if log is not None:
        log.close()
    if _live.get("folder"):
        shutil.rmtree(_live["folder"], ignore_errors=True)
    _live.clear()


def _refresh() -> None:
    if not running():       # the viewer's window was closed
        stop()
        return
    try:
        _export()
    except BakeError as e:
        print(f"pixelview live preview: {e}")


@persistent
def _on_save(*_args) -> None:
    _refresh()


@persistent
def _on_change(_scene, depsgraph=None) -> None:
    # a moved or edited object; not the selection changes that an export itself makes
    updates = getattr(depsgraph, "updates", ())
    if any(u.is_updated_geometry or u.is_updated_transform for u in updates):
        _live["dirty"] = True


def _on_timer():
    if not _live:
        return None
    if _live.get("dirty"):
        _refresh()
    return _live.get("interval")


class PIXELVIEW_OT_live_preview(bpy.types.Operator):
    """Open pixelview's viewer on the selection, exported again on each save"""

    bl_idname = "pixelview.live_preview"
    bl_label = "Live preview"

    def execute(self, context):
        if running():
            stop()
            self.report({"INFO"}, "pixelview live preview stopped")
            return {"FINISHED"}
        try:
            self.report({"INFO"}, start(context))
        except BakeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}


CLASSES = (PIXELVIEW_OT_live_preview,)
