"""Float64 reference of the G-buffer's vertex stage for animated meshes (docs/animation.md):
keyframe sampling (glTF 2.0, 3.11: LINEAR with slerp, STEP, CUBICSPLINE Hermite), the node
hierarchy, morph targets (eq. A1) and linear blend skinning (eq. A2), normals through the
exact inverse transpose (eq. A3).

Independent of the production posing (``scene/animation.py``) and of the shader: it starts
from what the loader read (nodes, skins, channels, the items' vertex data) and computes
everything else itself, per vertex, in float64.
"""

from __future__ import annotations

import dataclasses

import numpy as np


def quat_matrix(q) -> np.ndarray:
    x, y, z, w = np.asarray(q, np.float64) / np.linalg.norm(q)
    return np.array([[w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z]])


def slerp(a, b, u: float) -> np.ndarray:
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    if np.dot(a, b) < 0:
        b = -b
    c = min(1.0, float(np.dot(a, b)))
    th = np.arccos(c)
    if th < 1e-6:
        q = (1 - u) * a + u * b
    else:
        q = (np.sin((1 - u) * th) * a + np.sin(u * th) * b) / np.sin(th)
    return q / np.linalg.norm(q)


def sample_channel(ch, t: float) -> np.ndarray:
    """glTF 2.0 Appendix C: the value of one channel at ``t`` (clamped to the key range)."""
    tk, v = ch.times, ch.values
    cubic = ch.interpolation == "CUBICSPLINE"
    val = (lambda i: v[i][1]) if cubic else (lambda i: v[i])
    if len(tk) == 1 or t <= tk[0]:
        return np.array(val(0), np.float64)
    if t >= tk[-1]:
        return np.array(val(len(tk) - 1), np.float64)
    k = int(np.nonzero(tk <= t)[0][-1])
    td = tk[k + 1] - tk[k]
    u = (t - tk[k]) / td if td > 0 else 0.0
    if ch.interpolation == "STEP":
        return np.array(val(k), np.float64)
    if cubic:
        p0, b0 = v[k][1], v[k][2] * td
        p1, a1 = v[k + 1][1], v[k + 1][0] * td
        out = ((2 * u ** 3 - 3 * u ** 2 + 1) * p0 + (u ** 3 - 2 * u ** 2 + u) * b0
               + (-2 * u ** 3 + 3 * u ** 2) * p1 + (u ** 3 - u ** 2) * a1)
        if ch.path == "rotation":
            out = out / np.linalg.norm(out)
        return np.asarray(out, np.float64)
    if ch.path == "rotation":
        return slerp(val(k), val(k + 1), u)
    return (1 - u) * np.asarray(val(k), np.float64) + u * np.asarray(val(k + 1), np.float64)


def node_worlds(scene, animation, t: float) -> tuple[dict, dict]:
    """(node -> world matrix, node -> animated morph weights) at time ``t``."""
    values: dict = {}
    if animation is not None:
        for ch in animation.channels:
            values[(ch.node, ch.path)] = sample_channel(ch, t)
    world: dict = {}

    def local(n):
        node = scene.nodes[n]
        if node.matrix is not None:
            return np.asarray(node.matrix, np.float64)
        tr = values.get((n, "translation"), node.translation)
        q = values.get((n, "rotation"), node.rotation)
        s = values.get((n, "scale"), node.scale)
        m = np.eye(4)
        m[:3, :3] = quat_matrix(q) @ np.diag(s)
        m[:3, 3] = tr
        return m

    def get(n):
        if n not in world:
            p = scene.nodes[n].parent
            world[n] = local(n) if p is None else get(p) @ local(n)
        return world[n]

    for n in scene.nodes:
        get(n)
    weights = {n: v for (n, path), v in values.items() if path == "weights"}
    return world, weights


def posed_item(scene, item, animation, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(positions n x 3, unit normals n x 3) of ``item`` in world space at time ``t``."""
    world, anim_w = node_worlds(scene, animation, t)
    p = item.positions.astype(np.float64)
    nrm = item.normals.astype(np.float64)
    if item.morph is not None:
        w = anim_w.get(item.node, item.morph.weights)
        for k in range(item.morph.count):
            p = p + w[k] * item.morph.positions[k].astype(np.float64)
            if item.morph.normals is not None:
                nrm = nrm + w[k] * item.morph.normals[k].astype(np.float64)
    if item.skin is not None:
        skin = scene.skins[item.skin.skin]
        mats = [world[j] @ skin.inverse_bind[i] for i, j in enumerate(skin.joints)]
        mats.append(np.eye(4))                      # the bind-space identity slot
        mats = np.array(mats) @ item.offset          # the loader re-centred the vertices
        out_p = np.zeros_like(p)
        out_n = np.zeros_like(nrm)
        for v in range(len(p)):
            b = np.zeros((4, 4))
            for j, w in zip(item.skin.joints[v], item.skin.weights[v]):
                b += float(w) * mats[int(j)]
            out_p[v] = b[:3, :3] @ p[v] + b[:3, 3]
            a = b[:3, :3]
            if abs(np.linalg.det(a)) > 1e-300:
                out_n[v] = np.linalg.inv(a).T @ nrm[v]
        p, nrm = out_p, out_n
    else:
        m = world[item.node] @ item.offset
        p = p @ m[:3, :3].T + m[:3, 3]
        nrm = nrm @ np.linalg.inv(m[:3, :3])          # (M^-T n) as rows
    ln = np.linalg.norm(nrm, axis=1, keepdims=True)
    return p, np.where(ln > 0, nrm / np.where(ln > 0, ln, 1), 0.0)


def rest_anchor(scene, item, centre) -> np.ndarray:
    """The model anchor of ``item`` (docs/algorithm.md, "Dither anchors"): its vertices in the
    scene's rest pose (no animation) without morph deltas, relative to ``centre`` (n x 3
    float64), computed per vertex by ``posed_item``."""
    p, _ = posed_item(scene, dataclasses.replace(item, morph=None), None, 0.0)
    return p - np.asarray(centre, np.float64)
