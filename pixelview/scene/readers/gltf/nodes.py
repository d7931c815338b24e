"""glTF node hierarchy: the default scene (``scene``, else scene 0, else every root node) walked
parents first, local transforms (``matrix`` or TRS) composed in float64.

A node reached twice (a cycle or a shared child, both invalid glTF) is visited once, with a
warning; a node with a broken transform is skipped with its subtree.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...animation import trs_matrix
from ...model import Node
from .document import Bad, Doc, is_int


@dataclass
class Instance:
    """A node that draws a mesh: its index, name, mesh, world matrix, skin and morph weights
    (``node.weights``, checked later against the mesh's target count)."""

    node: int | None
    name: str
    mesh: int
    world: np.ndarray
    skin: object = None          # the node's 'skin' value as read (checked by skins.py)
    weights: list | None = None


@dataclass
class NodeTree:
    """The walked hierarchy: ``nodes`` (index -> Node, only those in the scene), ``order``
    (parents before children), ``instances`` (nodes with a mesh)."""

    nodes: dict = field(default_factory=dict)
    order: list = field(default_factory=list)
    instances: list = field(default_factory=list)


def _roots(doc: Doc) -> list | None:
    ctx, tree = doc.ctx, doc.tree
    if not doc.array("scenes"):
        return None
    si = tree.get("scene", 0)
    try:
        sc = doc.item("scenes", si, "scene")
        roots = sc.get("nodes", [])
        if not isinstance(roots, list):
            raise Bad(f"scene {si}: 'nodes' is not an array")
        return roots
    except Bad as e:
        ctx.warn(f"{e}; drawing all root nodes")
        return None


def walk(doc: Doc) -> NodeTree:
    """The node tree of the default scene and every node that instances a mesh."""
    ctx = doc.ctx
    nodes = doc.array("nodes")
    limits = ctx.limits
    limits.check_count(ctx, "nodes", len(nodes))
    out = NodeTree()
    roots = _roots(doc)
    if roots is None:
        children = set()
        for n in nodes:
            if isinstance(n, dict) and isinstance(n.get("children"), list):
                children.update(int(c) for c in n["children"] if is_int(c))
        roots = [i for i in range(len(nodes)) if i not in children]
        if not nodes and doc.array("meshes"):
            out.instances = [Instance(None, f"mesh {i}", i, np.eye(4))
                             for i in range(len(doc.array("meshes")))]
            return out
    seen = set()
    stack = [(r, np.eye(4), None, 1) for r in reversed(roots)]
    while stack:
        ni, parent, parent_index, depth = stack.pop()
        if depth > limits.node_depth:
            limits.check_count(ctx, "node_depth", depth, f"a node chain {depth:,} deep")
        try:
            node = doc.item("nodes", ni, "node")
            ni = int(ni)
            if ni in seen:
                ctx.warn(f"node {ni} is reached twice (a cycle or a shared child); drawn once")
                continue
            seen.add(ni)
            local, rec = node_matrix(node, f"node {ni}", parent_index)
        except Bad as e:
            ctx.warn(f"{e}; node skipped")
            continue
        out.nodes[ni] = rec
        out.order.append(ni)
        world = parent @ local
        name = node.get("name") if isinstance(node.get("name"), str) else f"node {ni}"
        if "mesh" in node:
            mi = node["mesh"]
            if is_int(mi) and 0 <= int(mi) < len(doc.array("meshes")):
                w = node.get("weights")
                out.instances.append(Instance(ni, name, int(mi), world, node.get("skin"),
                                              w if isinstance(w, list) else None))
            else:
                ctx.warn(f"node '{name}': mesh {mi!r} out of range, skipped")
        kids = node.get("children", [])
        if not isinstance(kids, list):
            ctx.warn(f"node '{name}': 'children' is not an array")
            continue
        stack.extend((c, world, ni, depth + 1) for c in reversed(kids))
    return out


def node_matrix(node: dict, what: str, parent: int | None = None) -> tuple:
    """The node's local matrix and its record for re-posing (``Node``)."""
    if node.get("matrix") is not None:
        m = np.array(Doc.numbers(node, "matrix", 16, None, what), dtype=np.float64)
        m = m.reshape(4, 4).T  # column-major
        return m, Node(parent=parent, matrix=m)
    t = np.array(Doc.numbers(node, "translation", 3, (0, 0, 0), what), np.float64)
    q = np.array(Doc.numbers(node, "rotation", 4, (0, 0, 0, 1), what), np.float64)
    s = np.array(Doc.numbers(node, "scale", 3, (1, 1, 1), what), np.float64)
    ln = np.linalg.norm(q)
    if not np.isfinite(ln) or ln == 0:
        raise Bad(f"{what}: rotation quaternion has zero or non-finite length")
    q = q / ln
    return trs_matrix(t, q, s), Node(parent=parent, translation=t, rotation=q, scale=s)


def transform_problem(t: np.ndarray) -> str | None:
    """Why a world matrix cannot draw (None: it can)."""
    if not np.isfinite(t).all():
        return "non-finite transform"
    if np.abs(t[3] - [0, 0, 0, 1]).max() > 1e-9:
        return "projective transform (last row not 0 0 0 1)"
    sv = np.linalg.svd(t[:3, :3], compute_uv=False)
    if not sv[0] > 0 or sv[-1] <= 1e-12 * sv[0]:
        return "zero scale (singular transform)"
    return None
