"""The glTF scene: nodes instancing meshes -> draw items, with skins, morph weights and
animations (a :class:`~pixelview.scene.model.ReadResult`).

- Each mesh is built once and its arrays are shared by all nodes that instance it.
- A node whose world transform is singular (a zero scale) or not finite is skipped with a
  warning; a negative scale is kept (``DrawItem.mirrored``).
- A skinned mesh's own node transform is ignored, as the specification says (its vertices go
  through the joints only); the rest pose is set by ``scene.animation.pose`` at load.
- Morph weights: ``node.weights`` override ``mesh.weights``; a wrong count is warned and the
  mesh's defaults used.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...model import MorphTargets, ReadResult
from .animations import read_animations
from .document import Doc, is_int
from .meshes import build_mesh
from .nodes import walk, transform_problem
from .skins import clean_mesh_influences, read_skins

#: Most draw items one file may produce (instancing can multiply them).
MAX_ITEMS = 20000


def build_scene(doc: Doc) -> ReadResult:
    ctx = doc.ctx
    tree = walk(doc)
    skins = read_skins(doc, tree.nodes)
    items = []
    meshes: dict[int, tuple] = {}
    cleaned: dict[tuple, list] = {}       # (mesh, skin) -> SkinWeights per item
    targets: dict[int, int] = {}
    for inst in tree.instances:
        mi = inst.mesh
        if mi not in meshes:
            meshes[mi] = build_mesh(doc, mi)
        mesh_items, defaults = meshes[mi]
        if not mesh_items:
            continue
        skin = _skin_of(doc, inst, skins, mesh_items)
        if skin is None:
            problem = transform_problem(inst.world)
            if problem:
                ctx.warn(f"node '{inst.name}': {problem}, skipped")
                continue
        weights = _weights(ctx, inst, defaults)
        if weights is not None and inst.node is not None:
            targets[inst.node] = len(weights)
        for k, item in enumerate(mesh_items):
            if len(items) >= MAX_ITEMS:
                ctx.warn(f"more than {MAX_ITEMS} draw items; the rest are not drawn")
                return _result(doc, tree, items, skins, targets)
            label = inst.name if len(mesh_items) == 1 else f"{inst.name}/{item.material.name}"
            sw = None
            if skin is not None:
                if (mi, skin) not in cleaned:        # every primitive at once: one warning
                    cleaned[(mi, skin)] = clean_mesh_influences(
                        mesh_items, skin, len(skins[skin].joints), ctx.warn)
                sw = cleaned[(mi, skin)][k]
            morph = None
            if item.morph is not None and weights is not None:
                morph = dataclasses.replace(item.morph, weights=weights)
            items.append(dataclasses.replace(
                item, name=label, node=inst.node, offset=item.transform,
                transform=(inst.world if sw is None else np.eye(4)) @ item.transform,
                skin=sw, morph=morph))
    return _result(doc, tree, items, skins, targets)


def _result(doc, tree, items, skins, targets) -> ReadResult:
    anims = read_animations(doc, tree.nodes, targets) if items else []
    return ReadResult(items=items, nodes=tree.nodes, node_order=tree.order, animations=anims,
                      skins=skins)


def _skin_of(doc: Doc, inst, skins: list, mesh_items: list) -> int | None:
    """The index of the instance's usable skin, or None (unskinned: warned when it had one)."""
    if inst.skin is None:
        return None
    has = any(it.skin is not None for it in mesh_items)
    if not is_int(inst.skin) or not 0 <= int(inst.skin) < len(skins):
        doc.ctx.warn(f"node '{inst.name}': skin {inst.skin!r} out of range; drawn unskinned")
        return None
    if skins[int(inst.skin)] is None:
        return None
    if not has:
        doc.ctx.warn(f"node '{inst.name}': skin {int(inst.skin)} but the mesh has no "
                     "JOINTS_0/WEIGHTS_0; drawn unskinned")
        return None
    if inst.node in skins[int(inst.skin)].joints:     # legal JSON, no sense (issue 23)
        doc.ctx.warn(f"node '{inst.name}' is a joint of its own skin {int(inst.skin)}: its "
                     "mesh moves with itself (drawn as the file says)")
    return int(inst.skin)


def _weights(ctx, inst, defaults):
    """The instance's morph weights (T,) or None when its mesh has no morph targets."""
    if defaults is None:
        return None
    if inst.weights is None:
        return defaults.copy()
    w = inst.weights
    if (len(w) != len(defaults) or not all(isinstance(x, (int, float)) and
                                          not isinstance(x, bool) for x in w)
            or not np.isfinite(np.array(w, dtype=np.float64)).all()):
        ctx.warn(f"node '{inst.name}': 'weights' is not {len(defaults)} finite numbers; the "
                 "mesh's weights used")
        return defaults.copy()
    return np.array(w, dtype=np.float64)
