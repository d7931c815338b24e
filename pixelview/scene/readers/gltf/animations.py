"""glTF animations: channels on a node's translation, rotation, scale or morph ``weights``,
with LINEAR, STEP or CUBICSPLINE samplers. A broken channel (unknown path, a node outside the
scene, key times not finite and ascending, a wrong value count or type) is skipped with a
one-line warning naming it; the rest of the clip plays."""

from __future__ import annotations

import numpy as np

from ...model import Animation, AnimationChannel
from .accessors import read_accessor
from .document import Bad, Doc, is_int

ANIMATED_PATHS = {"translation": 3, "rotation": 4, "scale": 3, "weights": None}
MAX_ANIMATIONS = 64


def read_animations(doc: Doc, nodes: dict, targets: dict) -> list:
    """The animations of the file. ``nodes``: the scene's nodes (index -> Node); ``targets``:
    node index -> morph target count of the mesh it draws (for ``weights`` channels)."""
    ctx = doc.ctx
    out = []
    anims = doc.array("animations")
    for ai, a in enumerate(anims[:MAX_ANIMATIONS]):
        what = f"animation {ai}"
        if not isinstance(a, dict):
            ctx.warn(f"{what}: not an object, skipped")
            continue
        name = a.get("name") if isinstance(a.get("name"), str) else what
        samplers = a.get("samplers") if isinstance(a.get("samplers"), list) else []
        channels = []
        for ci, ch in enumerate(a.get("channels") if isinstance(a.get("channels"), list)
                                else []):
            cw = f"animation '{name}' channel {ci}"
            try:
                channels.append(_checked_channel(doc, ch, samplers, nodes, targets, cw))
            except Bad as e:
                ctx.warn(f"{e}; channel skipped")
        if channels:
            duration = max(float(c.times[-1]) for c in channels)
            out.append(Animation(name=name, channels=channels, duration=duration))
    if len(anims) > MAX_ANIMATIONS:
        ctx.warn(f"{len(anims)} animations: only the first {MAX_ANIMATIONS} are read")
    return out


def _checked_channel(doc, ch, samplers, nodes, targets, cw) -> AnimationChannel:
    if not isinstance(ch, dict) or not isinstance(ch.get("target"), dict):
        raise Bad(f"{cw}: no target")
    path = ch["target"].get("path")
    if not isinstance(path, str) or path not in ANIMATED_PATHS:
        raise Bad(f"{cw}: unknown path {path!r}")
    ni = ch["target"].get("node")
    if not is_int(ni) or int(ni) not in nodes:
        raise Bad(f"{cw}: node {ni!r} is not in the scene")
    ni = int(ni)
    if path == "weights":
        k = targets.get(ni, 0)
        if k == 0:
            raise Bad(f"{cw}: node {ni} has no morph targets to weight")
    else:
        k = ANIMATED_PATHS[path]
        if nodes[ni].matrix is not None:
            raise Bad(f"{cw}: node {ni} has a matrix (glTF animates only TRS nodes)")
    si = ch.get("sampler")
    if not is_int(si) or not 0 <= int(si) < len(samplers) or \
            not isinstance(samplers[int(si)], dict):
        raise Bad(f"{cw}: sampler {si!r} out of range")
    return channel(doc, samplers[int(si)], ni, path, k, cw)


def channel(doc: Doc, sampler: dict, node: int, path: str, k: int,
            what: str) -> AnimationChannel:
    """One sampler read and checked: ``k`` components per key."""
    interp = sampler.get("interpolation", "LINEAR")
    if interp not in ("LINEAR", "STEP", "CUBICSPLINE"):
        raise Bad(f"{what}: unknown interpolation {interp!r}")
    times = read_accessor(doc, sampler.get("input"), f"{what} input", types=("SCALAR",))
    times = times.reshape(-1)
    if path == "weights":
        vals = read_accessor(doc, sampler.get("output"), f"{what} output", types=("SCALAR",))
    else:
        vals = read_accessor(doc, sampler.get("output"), f"{what} output",
                             types=("VEC4",) if k == 4 else ("VEC3",))
    n = len(times)
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
        raise Bad(f"{what}: key times not finite and ascending")
    if not np.all(np.isfinite(vals)):
        raise Bad(f"{what}: NaN/Inf key values")
    per_key = 3 if interp == "CUBICSPLINE" else 1
    if path == "weights":
        if vals.size != per_key * n * k:
            raise Bad(f"{what}: {vals.size} weights for {n} keys x {k} morph targets"
                      + (" x 3 (CUBICSPLINE)" if per_key == 3 else ""))
        vals = vals.reshape(n * per_key, k)
    if per_key == 3:
        if len(vals) != 3 * n:
            raise Bad(f"{what}: {len(vals)} CUBICSPLINE values for {n} keys (need {3 * n})")
        vals = vals.reshape(n, 3, k)
    elif len(vals) != n:
        raise Bad(f"{what}: {len(vals)} values for {n} keys")
    if path == "rotation":
        ln = np.linalg.norm(vals if interp != "CUBICSPLINE" else vals[:, 1], axis=-1)
        if np.any(ln == 0):
            raise Bad(f"{what}: zero-length rotation keys")
        if interp != "CUBICSPLINE":      # unit quaternions, as slerp assumes (files round
            vals = vals / ln[:, None]    # them to 3 digits: |q| = 0.99985 in SimpleSkin)
    return AnimationChannel(node=node, path=path, times=times.astype(np.float64),
                            values=vals.astype(np.float64), interpolation=interp)
