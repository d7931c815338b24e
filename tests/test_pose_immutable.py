"""The loaded scene never changes after load (issue 25 item 2): posing and rendering a skinned and
morphed model at several times, through every way a pose reaches the chain (``set_pose``, a
request's pose, motion vectors from a previous pose, root motion removed, clip bounds, levels of
detail, the CPU deformation, the capture of posed vertices), leaves every array and field of the
loaded ``Scene`` as it was (a deep snapshot before and after); its data classes are frozen; and
two pipelines posing the same loaded scene differently in one process each draw their own pose's
image. The caches posing needs live in the objects that use them (``Poser``, ``PoseCache``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pixelview.bench.animation_rows import skinned_tube
from pixelview.chain.pipeline import Pipeline
from pixelview.chain.pose import Pose
from pixelview.chain.request import RenderRequest
from pixelview.params import ChainParams
from pixelview.scene.animation import Poser, deform, pose
from pixelview.scene.model import Animation, AnimationChannel, MorphTargets
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS

LUMBERJACK = MODELS / "animated" / "lumberjack" / "lumberjack.glb"
SIZE = (96, 80)


def skinned_morphed():
    """The generated tube (skinned to a chain of 6 joints, a bending clip) with two morph
    targets on the same item, their weights animated by the same clip: posed as ``load_scene``
    leaves a deforming scene (the rest pose's joint matrices and bounds)."""
    tube = skinned_tube(rings=24, segments=8, joints=6)
    it = tube.items[0]
    rng = np.random.default_rng(7)
    deltas = (0.05 * rng.standard_normal((2, len(it.positions), 3))).astype(np.float32)
    item = dataclasses.replace(it, morph=MorphTargets(deltas, None, np.zeros(2)))
    times = np.linspace(0.0, 1.0, 5)
    w = np.stack([0.5 + 0.5 * np.sin(2 * np.pi * times), 0.5 - 0.5 * np.cos(2 * np.pi * times)],
                 axis=1)
    clip = tube.animations[0]
    anim = Animation(clip.name, list(clip.channels) + [
        AnimationChannel(node=item.node, path="weights", times=times, values=w)], clip.duration)
    return pose(dataclasses.replace(tube, items=[item], animations=[anim]), None, 0.0)


def snapshot(obj, path: str = "scene", out: dict | None = None) -> dict:
    """Every array (dtype, shape, bytes), number, string and container of ``obj``, by path;
    every data class's attribute names too (an attribute added later is a change)."""
    out = {} if out is None else out
    if isinstance(obj, np.ndarray):
        out[path] = (obj.dtype.str, obj.shape, obj.tobytes())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out[path + ".__attrs__"] = (type(obj).__name__, tuple(sorted(vars(obj))))
        for name in vars(obj):
            snapshot(getattr(obj, name), f"{path}.{name}", out)
    elif isinstance(obj, (list, tuple)):
        out[path + ".__len__"] = (type(obj).__name__, len(obj))
        for i, v in enumerate(obj):
            snapshot(v, f"{path}[{i}]", out)
    elif isinstance(obj, dict):
        out[path + ".__keys__"] = tuple(repr(k) for k in obj)
        for k, v in obj.items():
            snapshot(v, f"{path}[{k!r}]", out)
    else:
        out[path] = repr(obj)
    return out


def _same(a: dict, b: dict) -> list:
    return sorted(k for k in a.keys() | b.keys() if a.get(k) != b.get(k))


def _params(**kw) -> ChainParams:
    p = ChainParams().set("output", size=SIZE).set("camera", yaw=25, pitch=15)
    return p.set("lod", **kw) if kw else p


@pytest.mark.parametrize("make", [skinned_morphed, lambda: load_scene(LUMBERJACK)],
                         ids=["skinned-morphed", "lumberjack"])
def test_posing_and_rendering_leave_the_loaded_scene_unchanged(pipeline, make):
    scene = make()
    assert any(it.skin is not None for it in scene.items)
    before = snapshot(scene)
    assert all(f"scene.items[{i}].morph.positions" in before or it.morph is None
               for i, it in enumerate(scene.items))         # the snapshot reaches the arrays
    pipeline.set_scene(scene)
    d = scene.animations[0].duration
    p = _params()
    images = set()
    for f in (0.1, 0.45, 0.8):
        pipeline.set_pose(0, f * d)
        images.add(pipeline.render(p).final_rgba8().tobytes())
        pipeline.render(p, RenderRequest(pose=Pose(0, 0.5 * f * d, in_place=True),
                                         motion=True, previous_pose=Pose(0, f * d)))
        pipeline.scene.capture(0, np.eye(4))
        Poser(scene).pose(0, f * d, in_place=True)                 # posed bounds on the CPU
        for it in pose(scene, 0, f * d, bounds=False).items:
            deform(it)
    pipeline.clip_bounds(0, in_place=True)
    pipeline.render(_params(mode="auto"), RenderRequest(pose=Pose(0, 0.3 * d)))
    pipeline.set_pose(None)
    pipeline.render(p)
    assert len(images) == 3                          # the poses drew different images
    assert _same(before, snapshot(scene)) == []
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.items[0].transform = np.eye(4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.animations[0].duration = 2.0


def test_two_pipelines_pose_the_same_loaded_scene_each_its_own_way(gpu, pipeline):
    """Each pipeline's pose lives in its own ``PoseCache`` and GPU upload: interleaved frames
    of two pipelines posing one loaded scene at two times are each the image that pipeline's
    pose gives alone (8-bit images, same process and context: exact)."""
    scene = skinned_morphed()
    d = scene.animations[0].duration
    p = _params()
    pipeline.set_scene(scene)
    alone = {}
    for t in (0.2 * d, 0.7 * d):
        pipeline.set_pose(0, t)
        alone[t] = pipeline.render(p).final_rgba8().copy()
    assert not np.array_equal(alone[0.2 * d], alone[0.7 * d])
    other = Pipeline(gpu)
    try:
        other.set_scene(scene)
        pipeline.set_pose(0, 0.2 * d)
        other.set_pose(0, 0.7 * d)
        for _ in range(2):
            assert np.array_equal(pipeline.render(p).final_rgba8(), alone[0.2 * d])
            assert np.array_equal(other.render(p).final_rgba8(), alone[0.7 * d])
        for a, b in ((0.7 * d, 0.2 * d), (0.2 * d, 0.7 * d)):     # poses passed in
            got_a = pipeline.render(p, RenderRequest(pose=Pose(0, a))).final_rgba8().copy()
            got_b = other.render(p, RenderRequest(pose=Pose(0, b))).final_rgba8()
            assert np.array_equal(got_a, alone[a]) and np.array_equal(got_b, alone[b])
    finally:
        other.release()
