"""What a bake exports: the selected objects (a selected armature brings the meshes it deforms,
a selected skinned mesh its armature), checked, then written by Blender's own glTF exporter
with the custom properties as ``extras`` (the per-object ``pixelview`` settings) and every
action of the armature as its own glTF animation (named after the action).

The exporter's options differ between Blender versions: 3.4's exporter exports each action of
the file's one armature with ``export_nla_strips`` and ``export_anim_single_armature``; 3.6 and
later name it ``export_animation_mode='ACTIONS'``. The options are chosen from what the
installed exporter declares.
"""

from __future__ import annotations

import os

import bpy

from .command import BakeError


def _armature_of(obj):
    for m in getattr(obj, "modifiers", ()):
        if m.type == "ARMATURE" and m.object is not None:
            return m.object
    if obj.parent is not None and obj.parent.type == "ARMATURE":
        return obj.parent
    return None


def bake_objects(context) -> list:
    """The objects a bake exports: the selection with the armatures and meshes that belong to
    it. Raises BakeError when nothing can be drawn."""
    chosen = list(context.selected_objects)
    if not chosen:
        raise BakeError("select the objects to bake (a mesh, or an armature and its meshes)")
    objs = {o.name: o for o in chosen}
    for o in chosen:
        if o.type == "ARMATURE":
            for c in context.scene.objects:
                if c.type == "MESH" and _armature_of(c) is o:
                    objs.setdefault(c.name, c)
        elif o.type == "MESH" and _armature_of(o) is not None:
            a = _armature_of(o)
            objs.setdefault(a.name, a)
    if not any(o.type == "MESH" for o in objs.values()):
        raise BakeError("no mesh among the selected objects: nothing for pixelview to draw")
    return sorted(objs.values(), key=lambda o: o.name)


def action_fcurves(action):
    """An action's F-curves on every Blender version (5.0's layered actions have no
    ``Action.fcurves``: they sit in channel bags)."""
    curves = getattr(action, "fcurves", None)
    if curves is not None:
        return list(curves)
    out = []
    for layer in getattr(action, "layers", ()):
        for strip in layer.strips:
            for bag in getattr(strip, "channelbags", ()):
                out += list(bag.fcurves)
    return out


def bone_actions(armature) -> list:
    """The file's actions that move bones of ``armature``."""
    bones = {b.name for b in armature.data.bones}
    out = []
    for act in bpy.data.actions:
        for fc in action_fcurves(act):
            p = fc.data_path
            if p.startswith('pose.bones["') and p.split('"')[1] in bones:
                out.append(act)
                break
    return out


def bake_clips(objs) -> list[str]:
    """The clips a bake plays: the checked actions of the selection's armature ([] = stills,
    when no armature is selected or every action is unchecked). Raises BakeError for an
    armature without actions, or for two armatures."""
    armatures = [o for o in objs if o.type == "ARMATURE"]
    if len(armatures) > 1:
        raise BakeError(f"{len(armatures)} armatures selected: bake one character at a time")
    if not armatures:
        return []
    acts = bone_actions(armatures[0])
    if not acts:
        raise BakeError(f"armature '{armatures[0].name}' has no actions: nothing to animate "
                        "(give it an action first)")
    return [a.name for a in acts if getattr(a, "pixelview_bake", True)]


def _gltf_options() -> dict:
    props = bpy.ops.export_scene.gltf.get_rna_type().properties.keys()
    kw = dict(export_format="GLB", use_selection=True, export_extras=True,
              export_animations=True, export_skins=True, export_yup=True)
    if "export_animation_mode" in props:          # Blender 3.6 and later
        kw["export_animation_mode"] = "ACTIONS"
    else:                                         # 3.4, 3.5
        kw["export_nla_strips"] = True
        kw["export_anim_single_armature"] = True
    for k in ("export_force_sampling", "export_def_bones"):
        if k in props:
            kw[k] = k == "export_force_sampling"
    return {k: v for k, v in kw.items() if k in props}


def export_glb(context, objs, path: str) -> None:
    """Write ``objs`` to ``path`` (GLB) with Blender's glTF exporter; the selection and the
    active object are as they were afterwards. Raises BakeError."""
    view_layer = context.view_layer
    before = [o for o in context.scene.objects if o.select_get()]
    active = view_layer.objects.active
    try:
        for o in context.scene.objects:
            o.select_set(o in objs)
        view_layer.objects.active = objs[0]
        res = bpy.ops.export_scene.gltf(filepath=path, **_gltf_options())
    except RuntimeError as e:
        raise BakeError(f"glTF export failed: {str(e).strip().splitlines()[-1]}") from None
    finally:
        for o in context.scene.objects:
            o.select_set(o in before)
        view_layer.objects.active = active
    if "FINISHED" not in res or not os.path.isfile(path):
        raise BakeError("glTF export failed (see Blender's console)")
