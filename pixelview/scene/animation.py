"""glTF animation: pose a loaded scene at a time of one of its clips (docs/animation.md).

A ``Poser`` poses one loaded scene; it owns what posing needs that does not change with time
(``pose_tables.PoseTables``: the node tree as arrays, each clip's channel groups) and each
clip's bounds, so the loaded ``Scene`` (frozen data classes) is never written: a pose is a new
``Scene`` value whose items share the loaded vertex arrays, with new transforms, joint matrices
and morph weights. The vertices are deformed on the GPU (``shaders/deform.vert``); the CPU
deformation here (:func:`deform`) serves the bounds only (framing a clip). The channels'
values at a time: ``keyframes`` (LINEAR / slerp, STEP, CUBICSPLINE, glTF 2.0 3.11)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .keyframes import sample, sample_values, trs_matrices, trs_matrix  # noqa: F401 (API)
from .model import Animation, Scene
from .pose_tables import PoseTables, root_node

__all__ = ["Poser", "clip_bounds", "deform", "fps_times", "frame_times", "pose",
           "remove_root_motion", "root_node", "sample", "sample_times", "sample_values",
           "trs_matrices", "trs_matrix", "world_matrices"]


class Poser:
    """Poses one loaded ``scene`` (never changed): :meth:`pose`, :meth:`world_matrices`,
    :meth:`clip_bounds`. It owns the scene's ``PoseTables`` (made here, once) and the clips'
    bounds (made on first use); whoever poses a scene again and again owns one (a pipeline's
    ``PoseCache``, a sprite check, a benchmark). The module's functions of the same names make
    a new one each call."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.tables = PoseTables(scene)
        self._clip_bounds: dict = {}     # (clip key, in_place) -> (clip, (AABB, displacement))

    def animation(self, animation: int | Animation | None) -> Animation | None:
        """The clip: an index into ``scene.animations``, the object, or None (the rest pose)."""
        return self.scene.animations[animation] if isinstance(animation, int) else animation

    def world(self, animation: Animation | None, t: float, in_place: bool = False):
        """(len(node_order) + 1 x 4 x 4 world matrices, the last an identity; node -> morph
        weights) at time ``t``; ``in_place``: the root's horizontal motion taken off."""
        tab = self.tables
        world, weights = tab.world(animation, t)
        if in_place and animation is not None:
            root = root_node(self.scene, animation)
            if root in tab.pos:
                world[:-1] = self._root_shift(animation, world[tab.pos[root]]) @ world[:-1]
        return world, weights

    def world_matrices(self, animation: int | Animation | None, t: float) -> dict:
        """Node index -> world matrix at time ``t`` (without an animation: the rest pose). The
        local matrices are made at once and composed by pointer jumping (``PoseTables``), not
        node by node."""
        world, _ = self.tables.world(self.animation(animation), t)
        return dict(zip(self.tables.order, world))

    def _root_shift(self, animation: Animation, root_world: np.ndarray) -> np.ndarray:
        """The translation that takes the root's horizontal (glTF x, z: +y is up)
        displacement since the clip's start off: the character walks on the spot."""
        start = self.tables.root_start(self.scene, animation)
        d = root_world[:3, 3] - start
        d[1] = 0.0
        back = np.eye(4)
        back[:3, 3] = -d
        return back

    def remove_root_motion(self, animation: Animation, world: dict, t: float) -> dict:
        """``world`` with the root node's horizontal (glTF x, z: +y is up) displacement since
        the clip's start taken off every node: the character walks on the spot."""
        root = root_node(self.scene, animation)
        if root is None or root not in world:
            return world
        back = self._root_shift(animation, world[root])
        return {n: back @ m for n, m in world.items()}

    def joint_matrices(self, item, world) -> tuple[np.ndarray, np.ndarray]:
        """``joint_matrices`` of ``item`` in this scene, the world array's joints found by
        the tables."""
        return joint_matrices(self.scene, item, world, self.tables)

    def pose(self, animation: int | Animation | None, t: float, in_place: bool = False,
             bounds: bool = True) -> Scene:
        """The scene at time ``t`` of ``animation`` (an index into ``scene.animations``, the
        object, or None: the rest pose): a new ``Scene`` whose items share their vertex arrays
        with the loaded one; transforms, joint matrices and morph weights are new.
        ``in_place``: the root's horizontal motion removed. ``bounds``: deforming items get
        their posed bounds (a CPU deformation; otherwise they keep the bounds they had)."""
        scene, tab = self.scene, self.tables
        world, weights = self.world(self.animation(animation), t, in_place)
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
                ch["transform"], ch["joint_matrices"] = self.joint_matrices(it, world)
            else:
                ch["transform"] = world[tab.pos[it.node]] @ it.offset
            new = dataclasses.replace(it, **ch)
            if it.deforms and bounds:
                new = dataclasses.replace(new, posed_bounds=_bounds(deform(new)))
            items.append(new)
        return dataclasses.replace(scene, items=items)

    def clip_bounds(self, animation: int | Animation | None, in_place: bool = False):
        """``(world AABB 2 x 3 over the whole clip, largest vertex displacement from the
        clip's first frame)``, made once per clip: a camera framing the AABB does not move
        while the clip plays; a zero displacement means the clip moves nothing visible."""
        anim = self.animation(animation)
        if anim is None:
            return self.scene.bounds(), 0.0
        key = (id(anim), bool(in_place))
        hit = self._clip_bounds.get(key)
        if hit is None or hit[0] is not anim:
            hit = self._clip_bounds[key] = (anim, self._clip_bounds_of(anim, in_place))
        return hit[1]

    def _clip_bounds_of(self, anim: Animation, in_place: bool):
        lo, hi, moved = None, None, 0.0
        first = None
        for t in sample_times(anim):
            posed = self.pose(anim, float(t), in_place=in_place, bounds=False)
            pts = [deform(it) for it in posed.items]
            b = np.array([_bounds(p) for p in pts])
            lo = b[:, 0].min(axis=0) if lo is None else np.minimum(lo, b[:, 0].min(axis=0))
            hi = b[:, 1].max(axis=0) if hi is None else np.maximum(hi, b[:, 1].max(axis=0))
            if first is None:
                first = pts
            else:
                moved = max(moved, max(float(np.abs(a - f).max()) for a, f in zip(pts, first)))
        return np.stack([lo, hi]), moved


def pose(scene: Scene, animation: int | Animation | None, t: float, in_place: bool = False,
         bounds: bool = True) -> Scene:
    """``Poser(scene).pose(animation, t, in_place, bounds)`` (one pose; to pose a scene again
    and again, own a ``Poser``)."""
    return Poser(scene).pose(animation, t, in_place, bounds)


def clip_bounds(scene: Scene, animation: int | Animation | None, in_place: bool = False):
    """``Poser(scene).clip_bounds(animation, in_place)``."""
    return Poser(scene).clip_bounds(animation, in_place)


def world_matrices(scene: Scene, animation: Animation | None, t: float) -> dict:
    """``Poser(scene).world_matrices(animation, t)``."""
    return Poser(scene).world_matrices(animation, t)


def remove_root_motion(scene: Scene, animation: Animation, world: dict, t: float) -> dict:
    """``Poser(scene).remove_root_motion(animation, world, t)``."""
    return Poser(scene).remove_root_motion(animation, world, t)


def joint_matrices(scene: Scene, item, world, tables: PoseTables | None = None) -> tuple[
        np.ndarray, np.ndarray]:
    """(reference transform R, J + 1 x 4 x 4 joint matrices relative to R) of a skinned item:
    ``R @ M_j = world(joint j) @ inverseBind_j @ offset`` (the offset re-centres the item's
    vertices), and ``M_J`` the bind-space identity. R is a translation to the joints' centre,
    so the float32 matrices on the GPU stay small. ``world``: node -> world matrix, or the
    ``PoseTables.world`` array of ``tables`` (the scene's)."""
    skin = scene.skins[item.skin.skin]
    eye = np.eye(4)
    if isinstance(world, np.ndarray):
        tables = tables if tables is not None else PoseTables(scene)
        wj = world[tables.joints(item.skin.skin, skin.joints)]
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


def sample_times(animation: Animation, samples: int = 48) -> np.ndarray:
    """Times that cover a clip: every key time and ``samples`` even steps (at most 256)."""
    keys = np.concatenate([c.times for c in animation.channels] + [
        np.linspace(0.0, animation.duration, samples + 1)])
    keys = np.unique(np.clip(keys, 0.0, animation.duration))
    if len(keys) > 256:
        keys = keys[np.linspace(0, len(keys) - 1, 256).round().astype(int)]
    return keys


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
