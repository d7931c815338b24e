"""Runs inside a real Blender (``blender -b --factory-startup --python THIS -- JOB.json``, or a
Python with the ``bpy`` module: ``python THIS JOB.json``), driven by tests/test_blender_addon.py.

It installs the add-on from its zip the way a user does (Preferences > Add-ons > Install, into
the user folder the test chose with BLENDER_USER_SCRIPTS), builds a tiny rigged, animated scene
(an armature with two bones, a box skinned to it, two actions), sets the per-object settings
with the add-on's operator, and runs the bake cases of the job. Each case's outcome is one line
``PVRESULT {json}`` on stdout, read by the test.
"""

from __future__ import annotations

import json
import math
import os
import sys

import bpy


def job_file() -> str:
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    return argv[-1]


def emit(**kw) -> None:
    print("PVRESULT " + json.dumps(kw), flush=True)


def link(obj):
    bpy.context.scene.collection.objects.link(obj)
    return obj


def armature(name: str, bones: list[str]):
    arm = link(bpy.data.objects.new(name, bpy.data.armatures.new(name)))
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    parent = None
    for i, b in enumerate(bones):
        eb = arm.data.edit_bones.new(b)
        eb.head, eb.tail = (0.0, 0.0, float(i)), (0.0, 0.0, float(i + 1))
        if parent is not None:
            eb.parent, eb.use_connect = parent, True
        parent = eb
    bpy.ops.object.mode_set(mode="OBJECT")
    return arm


def skinned_box(name: str, arm, bones: list[str]):
    """A 0.5-wide column from z = 0 to 2, four rings of four vertices, weighted to the bone
    whose span holds the ring (the middle ring half and half)."""
    zs = (0.0, 0.7, 1.0, 1.3, 2.0)
    verts = [(x, y, z) for z in zs for x, y in ((-.25, -.25), (.25, -.25), (.25, .25), (-.25, .25))]
    faces = [(0, 3, 2, 1), (16, 17, 18, 19)]
    for r in range(len(zs) - 1):
        for k in range(4):
            a, b = r * 4 + k, r * 4 + (k + 1) % 4
            faces.append((a, b, b + 4, a + 4))
    me = bpy.data.meshes.new(name)
    me.from_pydata(verts, [], faces)
    me.update()
    obj = link(bpy.data.objects.new(name, me))
    groups = [obj.vertex_groups.new(name=b) for b in bones]
    for r, z in enumerate(zs):
        idx = [r * 4 + k for k in range(4)]
        if z == 1.0:
            groups[0].add(idx, 0.5, "REPLACE")
            groups[1].add(idx, 0.5, "REPLACE")
        else:
            groups[0 if z < 1.0 else 1].add(idx, 1.0, "REPLACE")
    obj.parent = arm
    mod = obj.modifiers.new("Armature", "ARMATURE")
    mod.object = arm
    return obj


def animate(arm, name: str, bone: str, angle: float, last: int):
    """An action: ``bone`` bends by ``angle`` degrees and back over frames 1..last."""
    if arm.animation_data is None:
        arm.animation_data_create()
    act = bpy.data.actions.new(name)
    act.use_fake_user = True
    arm.animation_data.action = act
    pb = arm.pose.bones[bone]
    pb.rotation_mode = "XYZ"
    for f, a in ((1, 0.0), ((1 + last) // 2, angle), (last, 0.0)):
        pb.rotation_euler = (math.radians(a), 0.0, 0.0)
        pb.keyframe_insert("rotation_euler", frame=f)
    return act


def build_scene(job) -> dict:
    for o in list(bpy.data.objects):       # the factory startup's cube, camera and light
        bpy.data.objects.remove(o)
    scene = bpy.context.scene
    scene.render.fps = 24
    rig = armature("Rig", ["root", "arm"])
    body = skinned_box("Body", rig, ["root", "arm"])
    acts = [animate(rig, "Wave", "arm", 50.0, 13), animate(rig, "Bend", "arm", -70.0, 25)]
    lonely = armature("Lonely", ["l_root"])             # an armature and no mesh
    still = armature("Still", ["s_root", "s_tip"])      # a rigged mesh without actions
    skinned_box("StillBody", still, ["s_root", "s_tip"])
    for o in scene.objects:
        o.select_set(False)
    bpy.context.view_layer.objects.active = body
    body.select_set(True)
    bpy.ops.pixelview.object_settings(outline=False, toon_bands=3)
    return {"actions": {a.name: list(a.frame_range) for a in acts}, "fps": scene.render.fps,
            "body_settings": body["pixelview"].to_dict(), "rig": rig.name,
            "settings_operator": [p.identifier for p in
                                  bpy.ops.pixelview.object_settings.get_rna_type().properties],
            "lonely": lonely.name, "still": still.name}


def install_addon(job) -> None:
    bpy.ops.preferences.addon_install(filepath=job["zip"], overwrite=True)
    bpy.ops.preferences.addon_enable(module="pixelview_addon")
    import addon_utils

    loaded = [m.__name__ for m in addon_utils.modules() if m.__name__ == "pixelview_addon"]
    mod = sys.modules["pixelview_addon"]
    emit(case="installed", modules=loaded, path=mod.__file__)


def run_case(case: dict) -> None:
    prefs = bpy.context.preferences.addons["pixelview_addon"].preferences
    prefs.executable = case.get("executable", "")
    s = bpy.context.scene.pixelview
    for k, v in case.get("settings", {}).items():
        setattr(s, k, set(v) if k == "formats" else v)
    for o in bpy.context.scene.objects:
        o.select_set(o.name in case["select"])
    bpy.context.view_layer.objects.active = bpy.data.objects[case["select"][0]]
    try:
        res = bpy.ops.pixelview.bake()
        emit(case=case["name"], result=sorted(res), error=None, command=s.last_command)
    except RuntimeError as e:       # an ERROR report: bpy.ops raises with its text
        emit(case=case["name"], result=["CANCELLED"], error=str(e).strip(), command="")
    s.last_command = ""


def run_live(case: dict) -> None:
    """Live preview: start it on the selection, save the .blend twice (each save exports the
    file again, renamed over the one the viewer watches), then stop it."""
    from pixelview_addon import live

    prefs = bpy.context.preferences.addons["pixelview_addon"].preferences
    prefs.executable = case.get("executable", "")
    for o in bpy.context.scene.objects:
        o.select_set(o.name in case["select"])
    bpy.context.view_layer.objects.active = bpy.data.objects[case["select"][0]]
    out = {"case": case["name"]}
    try:
        bpy.ops.pixelview.live_preview()
    except RuntimeError as e:
        emit(error=str(e).strip(), **out)
        return
    path = live._live["path"]
    out.update(running=live.running(), path=path, argv=live._live["proc"].args,
               inodes=[os.stat(path).st_ino])
    rig = bpy.data.objects[case["select"][0]]
    for i in range(2):
        rig.location.x += 0.5
        bpy.ops.wm.save_as_mainfile(filepath=case["blend"])
        out["inodes"].append(os.stat(path).st_ino)
    out["still_running"] = live.running()
    folder = live._live["folder"]
    bpy.ops.pixelview.live_preview()            # again: stops
    out.update(stopped=not live.running(), folder_gone=not os.path.exists(folder), error=None)
    emit(**out)


def main() -> None:
    with open(job_file()) as f:
        job = json.load(f)
    emit(case="version", version=list(bpy.app.version))
    install_addon(job)
    emit(case="scene", **build_scene(job))
    for case in job["cases"]:
        (run_live if case.get("live") else run_case)(case)


if __name__ == "__main__":
    main()
