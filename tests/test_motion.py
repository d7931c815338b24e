"""The pose as a value passed with the request (``RenderRequest.pose``; pixelview/chain/pose.py) and
the motion vectors it makes possible (``RenderRequest.motion``; passes/motion.py,
docs/algorithm.md "Motion vectors"): GPU against the float64 reference
(``reference/motion.py``) for a rigid motion with a moving camera, the previous skinned pose
against ``reference.skinning.posed_item``, and the ``motion`` buffer of a sprite sheet.

Tolerances: previous positions within 0.05 pixel and depths within 1e-4 of the radius (float32
depth, reconstructed); posed vertices within 2e-5 of the radius (the skinning parity's)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from PIL import Image

from pixelview.sprites import render as sprites
from pixelview.params import ChainParams
from pixelview.chain.pose import REST, Pose
from pixelview.reference.motion import previous_positions
from pixelview.reference.skinning import posed_item
from pixelview.chain.request import RenderRequest
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS
from scenes import primitive_scene

LUMBERJACK = MODELS / "animated" / "lumberjack" / "lumberjack.glb"
SIZE = (160, 112)


def _params(projection):
    return ChainParams().set("output", size=SIZE).set("camera", projection=projection,
                                                      yaw=20, pitch=15)


def _turn(c, deg):
    t = np.radians(deg)
    m = np.eye(4)
    m[:3, :3] = [[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]]
    a, b = np.eye(4), np.eye(4)
    a[:3, 3], b[:3, 3] = -c, c
    return b @ m @ a


@pytest.mark.parametrize("fixture", ["pipeline", "pipeline33"])
@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_motion_vectors_match_the_reference(request, fixture, projection):
    pipe = request.getfixturevalue(fixture)
    scene = primitive_scene()
    pipe.set_scene(scene)
    sg = pipe.scene
    M = _turn(sg.rest_center, 12.0)       # this frame: every node turned; before: at rest
    sg.pose([dataclasses.replace(it, transform=M @ it.transform) for it in scene.items])
    p = _params(projection)
    prev_cam = p.camera.replace(yaw=17.0, pan_x=0.05)
    f = pipe.render(p, RenderRequest(motion=True, previous_pose=REST,
                                     previous_camera=prev_cam))
    m = f.read("motion").astype(np.float64)
    depth = f.read("depth").astype(np.float64)
    cov = depth > 0
    assert cov.mean() > 0.2 and np.array_equal(m[..., 3] > 0, cov)
    prev = pipe.render(p.set("camera", yaw=17.0, pan_x=0.05)).camera
    ref = previous_positions(depth, f.camera, prev, np.linalg.inv(M))
    assert np.abs(m[cov][:, :2] - ref[cov][:, :2]).max() <= 0.05
    assert np.abs(m[cov][:, 2] - ref[cov][:, 2]).max() <= 1e-4 * sg.radius
    here = np.argwhere(cov)[:, ::-1] + 0.5                     # pixel centres (x, y)
    assert np.hypot(*(m[cov][:, :2] - here).T).mean() > 1.0   # a real motion
    sg.pose(list(scene.items), rest=True)


def test_the_same_pose_and_camera_is_no_motion(pipeline):
    scene = load_scene(LUMBERJACK)
    pipeline.set_scene(scene)
    pose = Pose(0, 0.3)
    f = pipeline.render(_params("perspective"), RenderRequest(pose=pose, motion=True))
    m = f.read("motion")
    cov = m[..., 3] > 0
    ys, xs = np.nonzero(cov)
    assert cov.any()
    assert np.abs(m[cov][:, 0] - (xs + 0.5)).max() < 1e-3
    assert np.abs(m[cov][:, 1] - (ys + 0.5)).max() < 1e-3
    assert np.allclose(m[cov][:, 2], f.read("depth")[cov], rtol=1e-5)


def test_the_previous_skinned_pose_is_the_reference_pose(pipeline):
    scene = load_scene(LUMBERJACK)
    pipeline.set_scene(scene)
    d = scene.animations[0].duration
    f = pipeline.render(_params("perspective"), RenderRequest(
        pose=Pose(0, 0.5 * d), motion=True, previous_pose=Pose(0, 0.3 * d)))
    assert "motion" in f.stages
    mv = pipeline.scene.motion
    prev_items = pipeline.poses.items(pipeline.scene, Pose(0, 0.3 * d))
    for i, it in enumerate(scene.items):
        if not it.deforms:
            continue
        n = len(it.positions)
        with pipeline.gpu.activate():
            raw = mv.buffers[i].read()
        local = np.frombuffer(raw, np.float32).reshape(-1, 3)[:n]
        t = prev_items[i].transform
        world = local.astype(np.float64) @ t[:3, :3].T + t[:3, 3]
        ref, _ = posed_item(scene, it, scene.animations[0], 0.3 * d)
        assert np.abs(world - ref).max() <= 2e-5 * pipeline.scene.radius, it.name


def test_a_pose_passed_in_leaves_the_scene_and_the_pipeline_pose_alone(pipeline):
    scene = load_scene(LUMBERJACK)
    before = [it.transform.copy() for it in scene.items]
    pipeline.set_scene(scene)
    p = _params("orthographic")
    rest = pipeline.render(p).final_rgba8()
    posed = pipeline.render(p, RenderRequest(pose=Pose(0, 0.4))).final_rgba8()
    assert not np.array_equal(rest, posed)
    assert pipeline.pose == REST                      # the request's pose was its own
    assert np.array_equal(pipeline.render(p).final_rgba8(), rest)
    pipeline.set_pose(0, 0.4)
    assert np.array_equal(pipeline.render(p).final_rgba8(), posed)
    assert all(np.array_equal(a, it.transform) for a, it in zip(before, scene.items))


def test_an_animated_sprite_sheet_writes_a_motion_buffer(pipeline, tmp_path):
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS) \
        .set("sprites", directions=2, sprite_size=32, frames=4, animation=0) \
        .set("output", buffers=True)
    sheet = sprites.render_sheet(pipeline, p, "lj")
    written = sprites.write_sheet(sheet, tmp_path / "lj.png", p)
    names = [w.name for w in written]
    assert "lj.motion.png" in names
    with Image.open(tmp_path / "lj.motion.png") as im:
        assert "pixelview-motion" in im.text
        mo = np.asarray(im.convert("RGBA"))
    with Image.open(tmp_path / "lj.normal.png") as im:
        nrm = np.asarray(im.convert("RGBA"))
    assert np.array_equal(mo[..., 3] > 0, nrm[..., 3] > 0)     # covered where the model is
    cov = mo[..., 3] > 0
    assert (mo[cov][:, :2] != 128).any()                       # the walk moves something


def test_the_viewer_shows_the_motion_stage_of_a_playing_model(headless_viewer):
    v = headless_viewer(model=str(LUMBERJACK))
    v.core.loader.wait()
    v.frame(2)
    assert "motion" in v.core.stage_names()            # offered: the model has clips
    v.core.apply(stage="motion")
    v.frame(3)                                          # playing: each frame from the last
    assert v.core.player.playing and "motion" in v.core.frame.stages
    m = v.core.frame.read("motion")
    cov = m[..., 3] > 0
    ys, xs = np.nonzero(cov)
    assert cov.any() and np.isfinite(m).all()
    assert np.hypot(m[cov][:, 0] - xs - 0.5, m[cov][:, 1] - ys - 0.5).max() > 0.01


def test_the_motion_metric_agrees_with_the_camera_metric(pipeline):
    """The animation flicker metric (bench/stability_motion.py) carries pixels back by their
    motion vectors; for a camera move the camera rows' reprojection does the same: the two
    count the same pixels, and a snapped one-block pan with the block anchor changes none."""
    from pixelview.bench import stability as st
    from pixelview.bench.stability_motion import motion_change

    pipeline.set_scene(primitive_scene())
    for snap, anchor, pan in ((False, "screen", 0.013), (True, "block", None)):
        p = st.bench_params(SIZE, "orthographic", snap, anchor)
        a = pipeline.render(p, st.SPHERE)
        fa = st.capture(a)            # read now: the next render reuses the textures
        d = a.camera.block_world / a.camera.scene_radius if pan is None else pan
        q = p.set("camera", pan_x=d)
        b = pipeline.render(q, st.SPHERE.replace(motion=True, previous_camera=p.camera))
        fb = st.capture(b)
        border = st.BORDER_BLOCKS * p.pixelate.pixel_size
        cam = st.spurious_change(fa, fb, border)
        mot = motion_change(fa, fb, b.read("motion").astype(np.float64), border)
        assert mot.covered == cam.covered
        assert abs(mot.tracked - cam.tracked) <= 0.002 * cam.covered
        assert abs(mot.spurious - cam.spurious) <= 0.002 * cam.covered
        if snap:
            assert mot.spurious == 0 and mot.tracked > 0.9 * mot.covered
        else:
            assert mot.spurious > 0


def test_the_animation_rows_measure_every_clip_per_anchor():
    from pixelview.bench import stability_motion as sm

    path = MODELS / "animated" / "AnimatedMorphCube" / "AnimatedMorphCube.gltf"
    small = (("96", {"output": {"size": (96, 96)}, "pixelate": {"pixel_size": 4}}, "view"),)
    rows = sm.animation_rows([path], setups=small, fps=6.0)
    assert {r["anchor"] for r in rows} == set(sm.ANCHORS)
    assert all(0.0 <= r["spurious"] <= r["worst"] <= 1.0 for r in rows)
    assert any(r["spurious"] > 0 for r in rows)          # a morphing cube changes pixels
    g = sm.goals(rows)
    assert len(g) == len({r["clip"] for r in rows}) and "| AnimatedMorphCube |" in \
        sm.format_animation(rows)
