"""The deform pass (docs/animation.md, "On the GPU"): a deforming item is skinned once per pose
by transform feedback into buffers it owns, made once at upload; a frame drawn again without a
new pose skins nothing and gives the same pixels; posing allocates no GPU memory."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.params import ChainParams
from pixelview.scene.load import load_scene

from loader_util import MODELS

GREENMAN = MODELS / "animated" / "greenman" / "greenman.glb"


@pytest.mark.skipif(not GREENMAN.is_file(), reason="greenman missing")
def test_skinned_once_per_pose_into_buffers_made_once(pipeline):
    scene = load_scene(GREENMAN)
    pipeline.set_scene(scene)
    p = ChainParams().set("output", size=(64, 64))
    sg = pipeline.scene
    deforming = [g for g in sg.items if g.item.deforms]
    assert deforming and all(g.posed is not None and g.stale for g in deforming)
    anim = 2
    d = scene.animations[anim].duration
    pipeline.set_pose(anim, 0.1 * d)
    pipeline.render(p)                      # programs and chain targets made
    owners = pipeline.gpu.tracker.by_owner().get("scene", 0)
    objects = len(sg.res)
    frames = []
    for f in (0.2, 0.6):
        pipeline.set_pose(anim, f * d)
        assert all(g.stale for g in deforming), "a pose marks the posed buffers stale"
        a = pipeline.render(p).final_rgba8()
        assert not any(g.stale for g in deforming), "the draw posed them"
        b = pipeline.render(p).final_rgba8()   # no new pose: nothing is skinned again
        assert np.array_equal(a, b)
        frames.append(a)
    assert not np.array_equal(frames[0], frames[1]), "the pose reaches the pixels"
    assert pipeline.gpu.tracker.by_owner().get("scene", 0) == owners
    assert len(sg.res) == objects
    pipeline.set_pose(None)


@pytest.mark.parametrize("joints", [128, 400], ids=["uniform-block", "texture"])
def test_both_joint_stores_pose_like_the_reference(joints, pipeline):
    """Up to 341 joints the deform pass reads the joint rows from a uniform block, past that
    from a texture: both give the reference's posed vertices (tests/test_skinning_parity.py's
    tolerance)."""
    from pixelview.bench.animation_rows import skinned_tube
    from pixelview.reference.skinning import posed_item
    from pixelview.scene.animation import pose

    scene = skinned_tube(rings=2 * joints, segments=6, joints=joints)
    pipeline.set_scene(scene)
    g = pipeline.scene.items[0]
    store = type(g.joints).__name__
    assert store == ("Buffer" if joints * 3 <= 1024 else "Texture")
    anim = scene.animations[0]
    t = 0.37 * anim.duration
    pipeline.scene.pose(pose(scene, anim, t, bounds=False).items)
    gp, _ = pipeline.scene.capture(0, np.eye(4))
    rp, _ = posed_item(scene, scene.items[0], anim, t)
    radius = scene.center_radius()[1]
    assert np.abs(gp - rp).max() <= 2e-5 * radius
    pipeline.set_pose(None)
