"""glTF node animation: sample a channel at time t and pose the scene (docs/beyond.md,
"Sprite sheets"). Translation, rotation and scale of nodes, with LINEAR (rotation: slerp), STEP
and CUBICSPLINE interpolation, as the glTF 2.0 specification defines them (3.11); skinning and
morph targets are not animated. Posing changes only the items' transforms: the vertex data
(and its GPU upload) is shared."""

from __future__ import annotations

import dataclasses

import numpy as np

from .model import Animation, AnimationChannel, Scene


def trs_matrix(t, r, s) -> np.ndarray:
    """4 x 4 float64 from translation, rotation quaternion (x, y, z, w; normalised here) and
    scale: ``T R S``."""
    x, y, z, w = np.asarray(r, np.float64) / max(float(np.linalg.norm(r)), 1e-300)
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    m = np.eye(4)
    m[:3, :3] = rot * np.asarray(s, np.float64)[None, :]
    m[:3, 3] = t
    return m


def _slerp(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    d = float(np.dot(a, b))
    if d < 0.0:            # the shorter way round
        b, d = -b, -d
    if d > 0.9995:         # nearly equal: lerp (and renormalise)
        q = a + u * (b - a)
    else:
        th = np.arccos(min(d, 1.0))
        q = (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)
    return q / max(float(np.linalg.norm(q)), 1e-300)


def sample(ch: AnimationChannel, t: float) -> np.ndarray:
    """The channel's value at time ``t`` (clamped to its first and last key)."""
    times = ch.times
    cubic = ch.interpolation == "CUBICSPLINE"
    vals = ch.values
    key = (lambda i: vals[i, 1]) if cubic else (lambda i: vals[i])
    if t <= times[0] or len(times) == 1:
        v = key(0)
    elif t >= times[-1]:
        v = key(len(times) - 1)
    else:
        i = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = float(times[i]), float(times[i + 1])
        dt = t1 - t0
        u = (t - t0) / dt if dt > 0 else 0.0
        if ch.interpolation == "STEP":
            v = key(i)
        elif cubic:
            p0, m0 = vals[i, 1], dt * vals[i, 2]        # value, out-tangent of key i
            p1, m1 = vals[i + 1, 1], dt * vals[i + 1, 0]  # value, in-tangent of key i + 1
            u2, u3 = u * u, u * u * u
            v = ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0
                 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1)
        elif ch.path == "rotation":
            v = _slerp(np.asarray(key(i), np.float64), np.asarray(key(i + 1), np.float64), u)
        else:
            v = (1 - u) * key(i) + u * key(i + 1)
    v = np.asarray(v, np.float64)
    if ch.path == "rotation":
        v = v / max(float(np.linalg.norm(v)), 1e-300)
    return v


def world_matrices(scene: Scene, animation: Animation | None, t: float) -> dict:
    """Node index -> world matrix at time ``t`` (without an animation: the rest pose)."""
    over: dict = {}
    if animation is not None:
        for ch in animation.channels:
            over.setdefault(ch.node, {})[ch.path] = sample(ch, t)
    world: dict = {}
    for ni in scene.node_order:
        node = scene.nodes[ni]
        if node.matrix is not None:
            local = node.matrix
        else:
            o = over.get(ni, {})
            local = trs_matrix(o.get("translation", node.translation),
                               o.get("rotation", node.rotation), o.get("scale", node.scale))
        world[ni] = local if node.parent is None else world[node.parent] @ local
    return world


def pose(scene: Scene, animation: int | Animation | None, t: float) -> Scene:
    """The scene with every item's transform at time ``t`` of ``animation`` (an index into
    ``scene.animations`` or the object). The items share their arrays with ``scene``."""
    anim = scene.animations[animation] if isinstance(animation, int) else animation
    world = world_matrices(scene, anim, t)
    items = []
    for it in scene.items:
        if it.node is None or it.offset is None or it.node not in world:
            items.append(it)
        else:
            items.append(dataclasses.replace(it, transform=world[it.node] @ it.offset))
    return dataclasses.replace(scene, items=items)


def frame_times(animation: Animation, frames: int) -> np.ndarray:
    """``frames`` times evenly over one loop of the animation (the last key is the first)."""
    if frames <= 1 or animation.duration <= 0:
        return np.zeros(1)
    return np.arange(frames) * (animation.duration / frames)
