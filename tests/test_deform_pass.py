"""The deform pass (docs/animation.md, "On the GPU"): a deforming item is skinned once per pose
(a compute shader on GL 4.3, transform feedback on the GL 3.3 path) into buffers it owns, made
once at upload; a frame drawn again without a new pose skins nothing and gives the same pixels;
posing allocates no GPU memory; the two paths pose alike."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.params import ChainParams
from pixelview.chain.pipeline import Pipeline
from pixelview.scene.readers.load import load_scene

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


@pytest.mark.parametrize("gl", ["pipeline", "pipeline33"], ids=["compute", "feedback"])
@pytest.mark.parametrize("joints", [128, 400], ids=["uniform-block", "texture"])
def test_both_joint_stores_pose_like_the_reference(joints, gl, request):
    """Up to 341 joints the deform pass reads the joint rows from a uniform block, past that
    from a texture: both give the reference's posed vertices (tests/test_skinning_parity.py's
    tolerance), on both deform paths."""
    pipeline = request.getfixturevalue(gl)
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


ANIMATED = MODELS / "animated"
FILES = sorted(p for p in ANIMATED.glob("*/*") if p.suffix in (".gltf", ".glb")
               and "validator" not in p.parts[-2]) if ANIMATED.is_dir() else []


@pytest.mark.skipif(not FILES, reason="no animated test models")
def test_compute_and_feedback_paths_agree(pipeline, pipeline33):
    """deform.comp (GL 4.3) and deform.vert (transform feedback, GL 3.3) evaluate the same
    equations (shaders/common/deform.glsl) in float32: on every animated test model (4 and 8
    influences, position and normal morph deltas, 31 targets) their posed positions agree to
    1e-6 of the model's radius and their normals to 1e-5 relative (float32 rounding, the
    compilers may fuse multiply-adds differently), far inside the reference tolerances. The
    compute path blends per shared (joints, weights) row where the rows are shared enough
    (passes/deform.SharedBlends: lumberjack, spider, ...) and per vertex where not (greenman):
    both variants are met here."""
    from pixelview.scene.animation import pose

    checked = set()
    shared = set()
    for path in FILES:
        scene = load_scene(path)
        _, radius = scene.center_radius()
        anim = scene.animations[0] if scene.animations else None
        t = 0.37 * anim.duration if anim is not None else 0.0
        posed = pose(scene, anim, t, bounds=False).items
        out = []
        for p in (pipeline, pipeline33):
            p.set_scene(scene)
            p.scene.pose(posed)
            out.append([p.scene.capture(i, np.eye(4)) for i in range(len(posed))])
            kinds = {g.deformer.compute for g in p.scene.items if g.deformer}
            assert kinds == {p is pipeline}, path.name
            if p is pipeline:
                shared |= {g.deformer.blends is not None for g in p.scene.items
                           if g.deformer and g.item.skin is not None}
        for i, ((cp, cn), (fp, fn)) in enumerate(zip(*out)):
            if not scene.items[i].deforms:
                continue
            assert np.abs(cp - fp).max() <= 1e-6 * radius, f"{path.name} item {i}"
            scale = np.maximum(np.linalg.norm(fn, axis=1), 1e-30)
            assert (np.linalg.norm(cn - fn, axis=1) / scale).max() <= 1e-5, \
                f"{path.name} item {i}"
            it = scene.items[i]
            checked.add("skin8" if it.skin is not None and it.skin.influences > 4 else
                        "skin" if it.skin is not None else
                        "morph-normals" if it.morph.normals is not None else "morph")
    assert checked == {"skin", "skin8", "morph", "morph-normals"}, checked
    assert shared == {True, False}, shared
    pipeline.set_pose(None)
    pipeline33.set_pose(None)


def test_shared_blends_are_the_per_vertex_blend(gpu):
    """The benchmark's tube (60,000 vertices, 600 distinct influence rows) posed with the
    blends shared and per vertex, on the same GPU: the same positions to 1e-6 of the radius and
    normals to 1e-5 relative (B summed in float64 once per row against float32 per vertex)."""
    import pixelview.passes.deform as D
    from pixelview.bench.animation_rows import skinned_tube

    tube = skinned_tube(120, 50, 64)
    out = []
    for ratio in (D.SHARED_RATIO, 10 ** 9):
        old, D.SHARED_RATIO = D.SHARED_RATIO, ratio
        try:
            p = Pipeline(gpu)
            p.set_scene(tube)
            p.set_pose(0, 0.3)
            assert (p.scene.items[0].deformer.blends is not None) == (ratio == old)
            out.append(p.scene.capture(0, np.eye(4)))
            p.release()
        finally:
            D.SHARED_RATIO = old
    (sp, sn), (vp, vn) = out
    radius = tube.center_radius()[1]
    assert np.abs(sp - vp).max() <= 1e-6 * radius
    assert (np.linalg.norm(sn - vn, axis=1) / np.linalg.norm(vn, axis=1)).max() <= 1e-5


def test_shared_blends_skip_the_joint_upload(gpu):
    """Where the blends are shared the deform pass reads the rows of B, never the item's joint
    store, so the per-pose upload to it is skipped: a store filled with NaN before the pose is
    still NaN after it, and the posed vertices are the float64 reference's anyway
    (tests/test_skinning_parity.py's tolerance). With the blends per vertex the same pose
    overwrites the NaN (the pass reads it there)."""
    import pixelview.passes.deform as D
    from pixelview.bench.animation_rows import skinned_tube
    from pixelview.reference.skinning import posed_item
    from pixelview.scene.animation import pose

    tube = skinned_tube(rings=96, segments=6, joints=32)
    anim = tube.animations[0]
    t = 0.37 * anim.duration
    posed = pose(tube, anim, t, bounds=False).items
    rp, _ = posed_item(tube, tube.items[0], anim, t)
    radius = tube.center_radius()[1]
    for ratio in (D.SHARED_RATIO, 10 ** 9):
        old, D.SHARED_RATIO = D.SHARED_RATIO, ratio
        try:
            p = Pipeline(gpu)
            p.set_scene(tube)
            g = p.scene.items[0]
            shared = ratio == old
            assert (g.deformer.blends is not None) == shared
            assert g.deformer.reads_joints == (not shared)
            poison = np.full(g.joints.size // 4, np.nan, np.float32).tobytes()
            with gpu.activate():
                g.joints.write(poison)
            p.scene.pose(posed)
            gp, _ = p.scene.capture(0, np.eye(4))
            with gpu.activate():
                store = g.joints.read()
            p.release()
        finally:
            D.SHARED_RATIO = old
        assert (store == poison) == shared
        assert np.abs(gp - rp).max() <= 2e-5 * radius


def test_capture_releases_what_it_made_when_it_raises(gpu):
    """``SceneGPU.capture`` (the tests' read-back) makes a program, a feedback buffer and a
    vertex array per call and releases them also when it raises: here moderngl refuses the
    empty feedback buffer of an item posed with no vertices. In moderngl's ``context_gc``
    mode an object collected unreleased is queued on ``ctx.objects``; nothing live is."""
    import dataclasses
    import gc

    import moderngl
    from pixelview.bench.animation_rows import skinned_tube
    from _moderngl import InvalidObject

    p = Pipeline(gpu)
    p.set_scene(skinned_tube(rings=8, segments=6, joints=4))
    item = p.scene.items[0].item
    p.scene.capture(0, np.eye(4))                   # programs and targets made once
    ctx = gpu.ctx
    gc.collect()
    mode, ctx.gc_mode = ctx.gc_mode, "context_gc"
    queued = len(ctx.objects)
    try:
        p.scene.pose([dataclasses.replace(item, positions=item.positions[:0])])
        with pytest.raises(moderngl.Error):
            p.scene.capture(0, np.eye(4))
        gc.collect()
        new = list(ctx.objects)[queued:]
    finally:
        ctx.gc_mode = mode
        for _ in range(len(ctx.objects) - queued):
            ctx.objects.pop()
    leaked = [o for o in new if not isinstance(o, InvalidObject)]
    for o in leaked:
        o.release()
    p.release()
    assert not leaked, [type(o).__name__ for o in leaked]
