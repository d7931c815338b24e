"""The model-anchored dither (``dither.anchor`` 'surface' on a posed scene; docs/algorithm.md,
"Dither anchors"; passes/model_anchor.py): the G-buffer's vertex stage writes the rest-pose
position, read back by transform feedback against the float64 reference
(``reference.skinning.rest_anchor``) on every shared animated model; the anchor texture against
the world position moved back by a rigid motion; the anchor pass against
``reference.stable.model_thresholds``; still models draw the same bytes as the world anchor;
a morph target with NaN deltas leaves its blocks on the screen anchor with one warning.

Tolerances: anchor positions within 2e-5 of the model's radius (one float32 matrix product, as
the skinning parity); reconstructed world positions within 1e-4 of the radius (float32 depth);
the matrix entries may differ on 1e-3 of the blocks plus one (a sample on a cell border)."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from pixelview.gpu.context import GPU
from pixelview.params import ChainParams
from pixelview.passes.anchors import half_extent, surface_uniforms
from pixelview.passes.model_anchor import AnchorWarning
from pixelview.reference import stable as rstable
from pixelview.reference.skinning import rest_anchor
from pixelview.scene.readers.load import load_scene
from pixelview.scene.model import MorphTargets, Scene

from loader_util import MODELS
from scenes import primitive_scene

ANIMATED = MODELS / "animated"
FILES = sorted(p for p in ANIMATED.glob("*/*") if p.suffix in (".gltf", ".glb")
               and "validator" not in p.parts[-2]) if ANIMATED.is_dir() else []
SIZE = (160, 112)
POS_TOL = 2e-5


def _surface(projection="orthographic"):
    return ChainParams().set("output", size=SIZE).set("camera", projection=projection,
                                                      yaw=-25, pitch=15) \
        .set("dither", anchor="surface", palette="pico8")


@pytest.mark.parametrize("path", FILES + [MODELS / "CesiumMilkTruck.glb"],
                         ids=lambda p: p.parent.name if p.parent.name != "models" else p.stem)
def test_the_anchor_is_the_rest_pose_position(pipeline, path):
    scene = load_scene(path)
    pipeline.set_scene(scene)
    if scene.animations:
        pipeline.set_pose(0, 0.37 * scene.animations[0].duration)
    sg = pipeline.scene
    anchors = sg.model_anchors()
    radius = sg.radius
    for i, it in enumerate(scene.items):
        got = anchors.capture(i)
        ref = rest_anchor(scene, it, sg.rest_center) if it.node is not None else \
            (it.positions.astype(np.float64) @ it.transform[:3, :3].T + it.transform[:3, 3]
             - sg.rest_center)
        err = np.abs(got - ref).max() / radius if len(ref) else 0.0
        assert err <= POS_TOL, (it.name, err)


def test_the_anchors_are_made_on_their_own_context_whatever_is_current(pipeline):
    """Two GPUs in one process: a second one made current (as creating a context does) must
    not receive the first scene's anchor buffers (the order test_gpu_parity's GL 3.3 test then
    this file gave a GL error and anchors 0.9 of the radius off)."""
    scene = load_scene(ANIMATED / "RiggedSimple" / "RiggedSimple.glb")
    pipeline.set_scene(scene)
    pipeline.set_pose(0, 0.37 * scene.animations[0].duration)
    other = GPU.headless(max_version=330)      # current from now on
    try:
        sg = pipeline.scene
        anchors = sg.model_anchors()
        for i, it in enumerate(scene.items):
            err = np.abs(anchors.capture(i) - rest_anchor(scene, it, sg.rest_center)).max()
            assert err / sg.radius <= POS_TOL, (it.name, err)
    finally:
        other.release()


def test_still_models_draw_the_same_bytes_as_the_world_anchor(pipeline):
    pipeline.set_scene(primitive_scene())
    for projection in ("orthographic", "perspective"):
        a = pipeline.render(_surface(projection)).final_rgba8()
        b = pipeline.render(_surface(projection).set("dither", anchor="world")).final_rgba8()
        assert np.array_equal(a, b)
    scene = load_scene(ANIMATED / "lumberjack" / "lumberjack.glb")   # an animated one at rest
    pipeline.set_scene(scene)
    pipeline.set_pose(None)
    f = pipeline.render(_surface())
    assert "model_anchor" not in f.stages
    assert np.array_equal(f.final_rgba8(),
                          pipeline.render(_surface().set("dither", anchor="world")).final_rgba8())


def _rotation_about(c, deg):
    t = np.radians(deg)
    m = np.eye(4)
    m[:3, :3] = [[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]]
    shift, back = np.eye(4), np.eye(4)
    shift[:3, 3], back[:3, 3] = -c, c
    return back @ m @ shift


@pytest.mark.parametrize("projection,fixture", [("orthographic", "pipeline"),
                                                ("perspective", "pipeline"),
                                                ("perspective", "pipeline33")])
def test_a_rigid_motion_carries_the_pattern(request, projection, fixture):
    """Every node turned by 30 degrees about the centre: the anchor is the world position
    turned back (node-local), and the entries are the reference's (GL 4.5 and the GL 3.3
    path)."""
    pipeline = request.getfixturevalue(fixture)
    scene = primitive_scene()
    pipeline.set_scene(scene)
    sg = pipeline.scene
    c = sg.rest_center
    M = _rotation_about(c, 30.0)
    sg.pose([dataclasses.replace(it, transform=M @ it.transform) for it in scene.items])
    p = _surface(projection).set("dither", dither_size=2)
    f = pipeline.render(p)
    W, H = SIZE
    depth = f.read("depth").astype(np.float64)
    normal = f.read("normal").astype(np.float64)
    anchor = f.read("model_anchor").astype(np.float64)
    cam = f.camera
    z, _, _, pv = rstable.block_samples(depth, normal, None, W, H, 4, half_extent(cam),
                                        cam.ortho, cam.pixel_offset)
    world = pv @ cam.view[:3, :3] + (-cam.view[:3, :3].T @ cam.view[:3, 3])   # view -> world
    back = world @ np.linalg.inv(M)[:3, :3].T + np.linalg.inv(M)[:3, 3] - c
    cx, cy = rstable.block_centres(W, H, 4)
    a = anchor[cy][:, cx]
    cov = z > 0
    assert cov.mean() > 0.2 and (a[cov][:, 3] >= 1).all()
    assert np.abs(a[cov][:, :3] - back[cov]).max() <= 1e-4 * sg.radius
    got = np.rint(f.read("dither_index")).astype(np.int64)
    u = surface_uniforms(cam, p.dither)
    ref = rstable.model_thresholds(anchor, depth, W, H, 4, cam.ortho, u["cell_rel"],
                                   u["radius"], u["z_ref"], 2)
    assert np.count_nonzero(got != ref) <= 1e-3 * got.size + 1
    assert len(np.unique(got[cov])) > 16                               # a real pattern
    # the world anchor moved with the world: a different pattern on the turned scene
    w = np.rint(pipeline.render(p.set("dither", anchor="world")).read("dither_index"))
    assert np.count_nonzero(w[cov] != got[cov]) > 0.2 * cov.sum()
    sg.pose(list(scene.items), rest=True)


def test_nan_morph_deltas_keep_the_screen_anchor_with_one_warning(pipeline):
    base = primitive_scene()
    it = base.items[0]
    n = len(it.positions)
    deltas = np.zeros((1, n, 3), np.float32)
    deltas[0, ::3] = np.nan
    morphed = dataclasses.replace(it, morph=MorphTargets(deltas, None, np.zeros(1)),
                                  morph_weights=np.zeros(1))
    scene = Scene(items=[morphed] + list(base.items[1:]))
    pipeline.set_scene(scene)
    sg = pipeline.scene
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sg.pose(list(scene.items))
        f = pipeline.render(_surface().set("dither", dither_size=1))
        pipeline.render(_surface())
    mine = [w for w in caught if issubclass(w.category, AnchorWarning)]
    assert len(mine) == 1 and "not finite" in str(mine[0].message)
    anchor = f.read("model_anchor")
    assert np.isfinite(anchor).all()
    ids = f.read("ids")
    W, H = SIZE
    cx, cy = rstable.block_centres(W, H, 4)
    item_blocks = ids[cy][:, cx] == morphed.object_id
    assert item_blocks.any()
    got = np.rint(f.read("dither_index")).astype(np.int64)
    by, bx = np.nonzero(item_blocks)
    screen = rstable.BAYER_PAPER[by % 8, bx % 8]
    assert np.array_equal(got[by, bx], screen)
    assert np.isfinite(f.final_rgba8()).all()
