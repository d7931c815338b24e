"""What posing a loaded scene needs that does not change with time (``PoseTables``): its node
tree as arrays, the ancestor steps that compose world matrices by pointer jumping, and per clip
its channel groups and the nodes it moves. Owned by the ``Poser`` that poses the scene
(``scene.animation.Poser``); nothing here writes to the scene, its nodes or its clips."""

from __future__ import annotations

import numpy as np

from .keyframes import sample_values, trs_matrices
from .model import Animation, Scene


def channel_groups(animation: Animation) -> list:
    """The clip's channels grouped by (path, interpolation, key times): each group sampled in
    one vectorised call (exporters share one time accessor across a clip's channels). Made by
    the ``PoseTables`` that pose with it, kept there (the loaded clip is not changed)."""
    by: dict = {}
    for ch in animation.channels:
        k = (ch.path, ch.interpolation, ch.values.shape[1:], ch.times.tobytes())
        by.setdefault(k, []).append(ch)
    return [(chs[0].path, chs[0].interpolation, chs[0].times,
             [c.node for c in chs], np.stack([c.values for c in chs]))
            for chs in by.values()]


def root_node(scene: Scene, animation: Animation) -> int | None:
    """The clip's root-motion node: the shallowest node it translates (None: it translates
    none)."""
    def depth(n):
        d = 0
        while scene.nodes[n].parent is not None and d < len(scene.nodes):
            n, d = scene.nodes[n].parent, d + 1
        return d
    moved = {c.node for c in animation.channels if c.path == "translation"
             and c.node in scene.nodes}
    return min(moved, key=lambda n: (depth(n), n)) if moved else None


class PoseTables:
    """What posing a scene needs that does not change with time, made once per scene
    (``tables``): the nodes of ``node_order`` as arrays (rest translations, rotations, scales;
    the fixed matrices), the ancestor steps that compose the world matrices, and per clip and
    per skin the positions of their nodes. A scene's node tree is read once (posing never
    changes it)."""

    def __init__(self, scene: Scene) -> None:
        self.nodes = scene.nodes
        self.order = list(scene.node_order)
        nodes = [scene.nodes[n] for n in self.order]
        n = len(nodes)
        self.pos = {node: k for k, node in enumerate(self.order)}
        self.rest = {"translation": np.array([nd.translation for nd in nodes],
                                             np.float64).reshape(n, 3),
                     "rotation": np.array([nd.rotation for nd in nodes],
                                          np.float64).reshape(n, 4),
                     "scale": np.array([nd.scale for nd in nodes], np.float64).reshape(n, 3)}
        self.fixed = np.array([k for k, nd in enumerate(nodes) if nd.matrix is not None], int)
        self.fixed_matrices = np.array([nodes[k].matrix for k in self.fixed],
                                       np.float64).reshape(-1, 4, 4)
        parent = np.full(n, -1)
        for k, nd in enumerate(nodes):            # a parent outside node_order: a root
            if nd.parent is not None and nd.parent in self.pos:
                parent[k] = self.pos[nd.parent]
        self.parent = parent
        self.steps = _jumps(parent)
        self._rest: np.ndarray | None = None    # the rest pose's world matrices, made once
        self._moving: dict = {}                 # id(animation) -> (animation, _Moving)
        self._clips: dict = {}                  # id(animation) -> (animation, tables)
        self._skins: dict = {}                  # skin index -> joint positions
        self._starts: dict = {}                 # id(animation) -> (animation, root start)

    def valid_for(self, scene: Scene) -> bool:
        return scene.nodes is self.nodes and scene.node_order == self.order

    def clip(self, animation: Animation) -> list:
        """Per channel group of ``animation``: (group, positions in ``node_order`` of its
        channels' nodes, which channels those are)."""
        hit = self._clips.get(id(animation))
        if hit is None or hit[0] is not animation:
            out = []
            for grp in channel_groups(animation):
                k = [i for i, node in enumerate(grp[3]) if node in self.pos]
                out.append((grp, np.array([self.pos[grp[3][i]] for i in k], int),
                            np.array(k, int)))
            hit = self._clips[id(animation)] = (animation, out)
        return hit[1]

    def root_start(self, scene: Scene, animation: Animation) -> np.ndarray:
        """The world position of the clip's root-motion node at its start (``root_node``)."""
        hit = self._starts.get(id(animation))
        if hit is None or hit[0] is not animation:
            root = root_node(scene, animation)
            start = self.world(animation, 0.0)[0][self.pos[root]][:3, 3].copy()
            hit = self._starts[id(animation)] = (animation, start)
        return hit[1]

    def joints(self, skin_index: int, joints: list) -> np.ndarray:
        """Positions of a skin's joints in the world array (a joint outside the node tree: the
        identity slot at the end)."""
        idx = self._skins.get(skin_index)
        if idx is None:
            idx = self._skins[skin_index] = np.array(
                [self.pos.get(j, len(self.order)) for j in joints], int).reshape(-1)
        return idx

    def rest_world(self) -> np.ndarray:
        """len(node_order) + 1 x 4 x 4 world matrices of the rest pose (the last an identity),
        made once; the caller must not change them."""
        if self._rest is None:
            n = len(self.order)
            self._rest = self._compose(np.arange(n), self.rest, np.zeros(n, int), self.steps,
                                       np.eye(4)[None])
        return self._rest

    def _compose(self, at, trs, base, steps, below) -> np.ndarray:
        """World matrices of the nodes at positions ``at`` (parents first) from their TRS
        values: ``below[base] @ local``, then the ancestor ``steps`` among them."""
        w = trs_matrices(trs["translation"], trs["rotation"], trs["scale"])
        fixed = np.isin(at, self.fixed)
        if fixed.any():
            w[fixed] = self.fixed_matrices[np.searchsorted(self.fixed, at[fixed])]
        w = below[base] @ w
        for live, src in steps:
            w[live] = w[src] @ w[live]
        if len(at) == len(self.order):
            return np.concatenate([w, np.eye(4)[None]])
        return w

    def moving(self, animation: Animation):
        """The nodes ``animation`` moves: those its translation / rotation / scale channels
        target and every node below one (made once per clip). Only these are composed per
        time; every other node keeps its rest-pose world matrix."""
        hit = self._moving.get(id(animation))
        if hit is None or hit[0] is not animation:
            hit = self._moving[id(animation)] = (animation, _Moving(self, animation))
        return hit[1]

    def world(self, animation: Animation | None, t: float) -> tuple[np.ndarray, dict]:
        """(len(node_order) + 1 x 4 x 4 world matrices, the last an identity; node -> animated
        morph weights) at time ``t``. The cost is in the nodes the clip moves
        (:meth:`moving`), not in the whole tree: a deep chain of still nodes above a skinned
        mesh is composed once, for the rest pose."""
        world = self.rest_world().copy()
        weights: dict = {}
        if animation is None:
            return world, weights
        mv = self.moving(animation)
        trs = {path: a[mv.at].copy() for path, a in self.rest.items()}
        for (path, interp, times, nodes, values), at, which in self.clip(animation):
            vals = sample_values(times, values, interp, path, t)
            if path == "weights":
                weights.update(zip(nodes, vals))
            elif at.size:
                trs[path][mv.index[at]] = vals[which]
        if mv.at.size:
            world[mv.at] = self._compose(mv.at, trs, mv.base, mv.steps, world)
        return world, weights


def _jumps(parent: np.ndarray) -> list:
    """Pointer jumping over a forest (``parent``: -1 at a root): after step i, ``w[k]`` holds
    the product of the 2^i nearest locals up k's chain; log2(depth) batched products, not one
    per level of the tree."""
    steps = []
    anc = parent.copy()
    while True:
        live = np.flatnonzero(anc >= 0)
        if not live.size:
            return steps
        steps.append((live, anc[live]))
        anc[live] = anc[anc[live]]


class _Moving:
    """The nodes one clip moves (``PoseTables.moving``): their positions ``at`` in node order
    (parents first), ``index`` (position -> row of ``at``, -1 for a still node), ``base`` (the
    world row each composes onto: its parent's when the parent is still, else the identity
    row), and the pointer-jumping ``steps`` among them."""

    def __init__(self, tab: PoseTables, animation: Animation) -> None:
        n = len(tab.order)
        moved = np.zeros(n, bool)
        for (path, *_), at, _which in tab.clip(animation):
            if path != "weights":
                moved[at] = True
        parent = tab.parent
        flags = moved.tolist()
        for k, p in enumerate(parent.tolist()):        # parents come first in node order
            if p >= 0 and flags[p]:
                flags[k] = True
        self.at = np.flatnonzero(flags)
        self.index = np.full(n, -1)
        self.index[self.at] = np.arange(self.at.size)
        par = parent[self.at]
        inner = np.where(par >= 0, self.index[np.maximum(par, 0)], -1)
        self.base = np.where(inner >= 0, n, np.where(par >= 0, par, n))
        self.steps = _jumps(inner)
