"""glTF animation: sample a channel at time t and pose the scene (docs/animation.md).

Translation, rotation, scale and morph weights of nodes, with LINEAR (rotation: slerp), STEP
and CUBICSPLINE interpolation, as the glTF 2.0 specification defines them (3.11). Posing
changes the items' transforms, joint matrices and morph weights only: the vertex data (and its
GPU upload) is shared; the vertices are deformed on the GPU (``shaders/deform.vert``). The
CPU deformation here (:func:`deform`) serves the bounds only (framing a clip)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .model import Animation, AnimationChannel, Scene


def trs_matrix(t, r, s) -> np.ndarray:
    """4 x 4 float64 from translation, rotation quaternion (x, y, z, w; normalised here) and
    scale: ``T R S``."""
    return trs_matrices(np.asarray(t, np.float64).reshape(1, 3),
                        np.asarray(r, np.float64).reshape(1, 4),
                        np.asarray(s, np.float64).reshape(1, 3))[0]


def trs_matrices(t: np.ndarray, q: np.ndarray, s: np.ndarray) -> np.ndarray:
    """N x 4 x 4 ``T R S`` matrices from N x 3 translations, N x 4 quaternions (x, y, z, w;
    normalised here) and N x 3 scales, at once."""
    q = q / np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-300)
    x, y, z, w = q.T
    r = np.empty((len(q), 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - z * w)
    r[:, 0, 2] = 2 * (x * z + y * w)
    r[:, 1, 0] = 2 * (x * y + z * w)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - x * w)
    r[:, 2, 0] = 2 * (x * z - y * w)
    r[:, 2, 1] = 2 * (y * z + x * w)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    m = np.zeros((len(q), 4, 4))
    m[:, :3, :3] = r * s[:, None, :]
    m[:, :3, 3] = t
    m[:, 3, 3] = 1.0
    return m


def _slerp_rows(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    """Row-wise slerp of C x 4 unit quaternions, the shorter way round; lerp (renormalised)
    where the keys are (nearly) equal: ``dot > 1 - 1e-10`` (the common 0.9995 threshold is off
    by up to 4e-5 of the radius on SimpleSkin)."""
    d = np.einsum("ij,ij->i", a, b)
    b = np.where(d[:, None] < 0, -b, b)
    d = np.abs(d)
    near = d > 1.0 - 1e-10
    th = np.arccos(np.minimum(d, 1.0))
    st = np.where(near, 1.0, np.sin(th))
    wa = np.where(near, 1.0 - u, np.sin((1.0 - u) * th) / st)
    wb = np.where(near, u, np.sin(u * th) / st)
    return wa[:, None] * a + wb[:, None] * b


def sample_values(times: np.ndarray, values: np.ndarray, interpolation: str, path: str,
                  t: float) -> np.ndarray:
    """C channels with the same key ``times`` at once: ``values`` C x n x k (C x n x 3 x k for
    CUBICSPLINE: in-tangent, value, out-tangent); returns C x k at time ``t`` (clamped to the
    first and last key)."""
    cubic = interpolation == "CUBICSPLINE"
    key = (lambda i: values[:, i, 1]) if cubic else (lambda i: values[:, i])
    n = len(times)
    if t <= times[0] or n == 1:
        v = key(0)
    elif t >= times[-1]:
        v = key(n - 1)
    else:
        i = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = float(times[i]), float(times[i + 1])
        dt = t1 - t0
        u = (t - t0) / dt if dt > 0 else 0.0
        if interpolation == "STEP":
            v = key(i)
        elif cubic:
            p0, m0 = values[:, i, 1], dt * values[:, i, 2]          # value, out-tangent of i
            p1, m1 = values[:, i + 1, 1], dt * values[:, i + 1, 0]  # value, in-tangent of i+1
            u2, u3 = u * u, u * u * u
            v = ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0
                 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1)
        elif path == "rotation":
            v = _slerp_rows(key(i), key(i + 1), u)
        else:
            v = (1 - u) * key(i) + u * key(i + 1)
    v = np.asarray(v, np.float64)
    if path == "rotation":
        v = v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300)
    return v


def sample(ch: AnimationChannel, t: float) -> np.ndarray:
    """The channel's value at time ``t`` (clamped to its first and last key)."""
    return sample_values(ch.times, ch.values[None], ch.interpolation, ch.path, t)[0]


def _groups(animation: Animation) -> list:
    """The clip's channels grouped by (path, interpolation, key times): each group sampled in
    one vectorised call (exporters share one time accessor across a clip's channels)."""
    if animation.groups is None:
        by: dict = {}
        for ch in animation.channels:
            k = (ch.path, ch.interpolation, ch.values.shape[1:], ch.times.tobytes())
            by.setdefault(k, []).append(ch)
        animation.groups = [(chs[0].path, chs[0].interpolation, chs[0].times,
                             [c.node for c in chs], np.stack([c.values for c in chs]))
                            for chs in by.values()]
    return animation.groups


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
            for grp in _groups(animation):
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


def tables(scene: Scene) -> PoseTables:
    """The scene's ``PoseTables`` (made on first use)."""
    t = scene.pose_tables
    if t is None or not t.valid_for(scene):
        t = scene.pose_tables = PoseTables(scene)
    return t


def world_matrices(scene: Scene, animation: Animation | None, t: float) -> dict:
    """Node index -> world matrix at time ``t`` (without an animation: the rest pose). The
    local matrices are made at once and composed by pointer jumping (``PoseTables``), not
    node by node."""
    tab = tables(scene)
    world, _ = tab.world(animation, t)
    return dict(zip(tab.order, world))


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


def _root_shift(scene: Scene, animation: Animation, root_world: np.ndarray) -> np.ndarray:
    """The translation that takes the root's horizontal (glTF x, z: +y is up) displacement
    since the clip's start off: the character walks on the spot."""
    start = tables(scene).root_start(scene, animation)
    d = root_world[:3, 3] - start
    d[1] = 0.0
    back = np.eye(4)
    back[:3, 3] = -d
    return back


def remove_root_motion(scene: Scene, animation: Animation, world: dict, t: float) -> dict:
    """``world`` with the root node's horizontal (glTF x, z: +y is up) displacement since the
    clip's start taken off every node: the character walks on the spot."""
    root = root_node(scene, animation)
    if root is None or root not in world:
        return world
    back = _root_shift(scene, animation, world[root])
    return {n: back @ m for n, m in world.items()}


def joint_matrices(scene: Scene, item, world) -> tuple[np.ndarray, np.ndarray]:
    """(reference transform R, J + 1 x 4 x 4 joint matrices relative to R) of a skinned item:
    ``R @ M_j = world(joint j) @ inverseBind_j @ offset`` (the offset re-centres the item's
    vertices), and ``M_J`` the bind-space identity. R is a translation to the joints' centre,
    so the float32 matrices on the GPU stay small. ``world``: node -> world matrix, or the
    scene's ``PoseTables.world`` array."""
    skin = scene.skins[item.skin.skin]
    eye = np.eye(4)
    if isinstance(world, np.ndarray):
        wj = world[tables(scene).joints(item.skin.skin, skin.joints)]
    else:
        wj = np.array([world.get(j, eye) for j in skin.joints]).reshape(-1, 4, 4)
    jw = wj @ skin.inverse_bind
    ref = np.eye(4)
    centre = wj[:, :3, 3].mean(axis=0)
    if np.isfinite(centre).all() and np.abs(centre).max() < 1e15:
        ref[:3, 3] = centre
    inv = np.eye(4)
    inv[:3, 3] = -ref[:3, 3]
    mats = np.concatenate([jw, eye[None]]) @ item.offset
    mats = inv @ mats
    if not np.isfinite(mats).all():           # a degenerate pose: the bind pose instead
        mats = np.repeat((inv @ item.offset)[None], len(mats), axis=0)
    return ref, mats


def deform(item, local: bool = False) -> np.ndarray:
    """The item's posed vertices (n x 3 float64, world; ``local``: in the item's transform
    frame): morph deltas, then linear blend skinning, vectorised."""
    p = item.positions.astype(np.float64)
    if item.morph is not None and item.morph_weights is not None:
        w = item.morph_weights
        nz = np.flatnonzero(w)
        if nz.size:
            p = p + np.einsum("t,tnc->nc", w[nz], item.morph.positions[nz].astype(np.float64))
    if item.skin is not None and item.joint_matrices is not None:
        m = item.joint_matrices[:, :3, :]                                   # J+1 x 3 x 4
        blend = np.einsum("nk,nkij->nij", item.skin.weights.astype(np.float64),
                          m[item.skin.joints.astype(np.int64)])
        p = np.einsum("nij,nj->ni", blend[:, :, :3], p) + blend[:, :, 3]
    if local:
        return p
    return p @ item.transform[:3, :3].T + item.transform[:3, 3]


def _bounds(p: np.ndarray) -> np.ndarray:
    return np.stack([p.min(axis=0), p.max(axis=0)])


def pose(scene: Scene, animation: int | Animation | None, t: float, in_place: bool = False,
         bounds: bool = True) -> Scene:
    """The scene at time ``t`` of ``animation`` (an index into ``scene.animations``, the
    object, or None: the rest pose). The items share their vertex arrays with ``scene``;
    transforms, joint matrices and morph weights are new. ``in_place``: the root's horizontal
    motion removed. ``bounds``: deforming items get their posed bounds (a CPU deformation;
    otherwise they keep the bounds they had)."""
    anim = scene.animations[animation] if isinstance(animation, int) else animation
    tab = tables(scene)
    world, weights = tab.world(anim, t)
    if in_place and anim is not None:
        root = root_node(scene, anim)
        if root in tab.pos:
            world[:-1] = _root_shift(scene, anim, world[tab.pos[root]]) @ world[:-1]
    items = []
    for it in scene.items:
        if it.node is None or it.offset is None or it.node not in tab.pos:
            items.append(it)
            continue
        ch = {}
        if it.morph is not None:
            w = weights.get(it.node)
            ch["morph_weights"] = np.array(it.morph.weights if w is None else w, np.float64)
        if it.skin is not None:
            ch["transform"], ch["joint_matrices"] = joint_matrices(scene, it, world)
        else:
            ch["transform"] = world[tab.pos[it.node]] @ it.offset
        new = dataclasses.replace(it, **ch)
        if it.deforms and bounds:
            new.posed_bounds = _bounds(deform(new))
        items.append(new)
    return dataclasses.replace(scene, items=items)


def sample_times(animation: Animation, samples: int = 48) -> np.ndarray:
    """Times that cover a clip: every key time and ``samples`` even steps (at most 256)."""
    keys = np.concatenate([c.times for c in animation.channels] + [
        np.linspace(0.0, animation.duration, samples + 1)])
    keys = np.unique(np.clip(keys, 0.0, animation.duration))
    if len(keys) > 256:
        keys = keys[np.linspace(0, len(keys) - 1, 256).round().astype(int)]
    return keys


def clip_bounds(scene: Scene, animation: int | Animation | None, in_place: bool = False):
    """``(world AABB 2 x 3 over the whole clip, largest vertex displacement from the clip's
    first frame)``: a camera framing the AABB does not move while the clip plays; a zero
    displacement means the clip moves nothing visible."""
    anim = scene.animations[animation] if isinstance(animation, int) else animation
    if anim is None:
        return scene.bounds(), 0.0
    lo, hi, moved = None, None, 0.0
    first = None
    for t in sample_times(anim):
        posed = pose(scene, anim, float(t), in_place=in_place, bounds=False)
        pts = [deform(it) for it in posed.items]
        b = np.array([_bounds(p) for p in pts])
        lo = b[:, 0].min(axis=0) if lo is None else np.minimum(lo, b[:, 0].min(axis=0))
        hi = b[:, 1].max(axis=0) if hi is None else np.maximum(hi, b[:, 1].max(axis=0))
        if first is None:
            first = pts
        else:
            moved = max(moved, max(float(np.abs(a - f).max()) for a, f in zip(pts, first)))
    return np.stack([lo, hi]), moved


def frame_times(animation: Animation, frames: int) -> np.ndarray:
    """``frames`` times evenly over one loop of the animation (the last key is the first)."""
    if frames <= 1 or animation.duration <= 0:
        return np.zeros(1)
    return np.arange(frames) * (animation.duration / frames)


def fps_times(animation: Animation, fps: float, loop: bool = True) -> np.ndarray:
    """Stepped frame times at ``fps``: ``round(duration x fps)`` frames (at least 1) at
    ``k / fps``; a looping clip does not repeat its first frame at the end, a clip played once
    ends on its last key."""
    n = max(1, int(round(animation.duration * fps)))
    if loop or n == 1:
        return np.arange(n) / float(fps) if animation.duration > 0 else np.zeros(1)
    return np.minimum(np.arange(n + 1) / float(fps), animation.duration)
