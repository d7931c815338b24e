"""glTF node animation: the loader reads translation / rotation / scale channels (LINEAR with
slerp for rotations, STEP, CUBICSPLINE), posing moves only the animated nodes' items, broken
channels are skipped with a warning, and sprite sheets play the animation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from pixelview.params import ChainParams
from pixelview.scene.animation import pose, sample, world_matrices
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS, GltfBuilder, cube


def animated_box(tmp_path, interpolation="LINEAR", path="translation", keys=None, extra=None):
    b = GltfBuilder()
    pos, idx = cube()
    m = b.mesh(pos, idx)
    still = b.node(m, translation=[-3.0, 0.0, 0.0])
    moving = b.node(m, name="mover")
    times = b.accessor(np.array([0.0, 1.0, 2.0], np.float32))
    if keys is None:
        keys = {"translation": [[0, 0, 0], [2, 0, 0], [2, 2, 0]],
                "rotation": [[0, 0, 0, 1], [0, math.sin(math.pi / 4), 0, math.cos(math.pi / 4)],
                             [0, 1, 0, 0]],
                "scale": [[1, 1, 1], [3, 1, 1], [1, 1, 1]]}[path]
    vals = np.asarray(keys, np.float32)
    if interpolation == "CUBICSPLINE":   # zero tangents around every key
        z = np.zeros_like(vals)
        vals = np.stack([z, vals, z], axis=1).reshape(-1, vals.shape[1])
    out = b.accessor(vals)
    anim = {"name": "move", "samplers": [{"input": times, "output": out,
                                          "interpolation": interpolation}],
            "channels": [{"sampler": 0, "target": {"node": moving, "path": path}}]}
    anim.update(extra or {})
    b.tree["animations"] = [anim]
    return load_scene(b.write_glb(tmp_path / "anim.glb")), still, moving


def item_of(scene, node):
    return next(it for it in scene.items if it.node == node)


def test_linear_translation_and_the_rest_pose(tmp_path):
    s, still, moving = animated_box(tmp_path)
    assert len(s.animations) == 1 and s.animations[0].duration == 2.0
    rest = pose(s, None, 0.0)
    for a, b in zip(s.items, rest.items):
        assert np.allclose(a.transform, b.transform, atol=1e-12)
    p = pose(s, 0, 0.5)
    shift = item_of(p, moving).transform[:3, 3] - item_of(s, moving).transform[:3, 3]
    assert np.allclose(shift, [1.0, 0.0, 0.0])
    assert np.allclose(item_of(p, still).transform, item_of(s, still).transform)
    assert np.allclose(item_of(pose(s, 0, 1.5), moving).transform[:3, 3] -
                       item_of(s, moving).transform[:3, 3], [2.0, 1.0, 0.0])
    assert np.allclose(pose(s, 0, 9.0).items[1].transform, pose(s, 0, 2.0).items[1].transform)


def test_step_and_cubic_spline(tmp_path):
    s, _, moving = animated_box(tmp_path, "STEP")
    assert np.allclose(sample(s.animations[0].channels[0], 0.99), [0, 0, 0])
    assert np.allclose(sample(s.animations[0].channels[0], 1.0), [2, 0, 0])
    s, _, moving = animated_box(tmp_path, "CUBICSPLINE")
    ch = s.animations[0].channels[0]
    assert ch.values.shape == (3, 3, 3)
    assert np.allclose(sample(ch, 0.5), [1, 0, 0])            # Hermite, zero tangents: midpoint
    assert np.allclose(sample(ch, 0.25), [2 * (3 * 0.25 ** 2 - 2 * 0.25 ** 3), 0, 0])


def test_rotation_is_slerped(tmp_path):
    s, _, moving = animated_box(tmp_path, path="rotation")
    q = sample(s.animations[0].channels[0], 0.5)              # halfway to 90 degrees about y
    assert np.isclose(np.linalg.norm(q), 1.0)
    assert np.isclose(2 * math.degrees(math.atan2(q[1], q[3])), 45.0)
    w = world_matrices(s, s.animations[0], 1.0)[moving]
    assert np.allclose(w[:3, :3] @ [1, 0, 0], [0, 0, -1], atol=1e-9)


def test_broken_channels_are_skipped_with_a_warning(tmp_path):
    extra = {"channels": [{"sampler": 0, "target": {"node": 99, "path": "translation"}},
                          {"sampler": 5, "target": {"node": 1, "path": "translation"}},
                          {"sampler": 0, "target": {"node": 1, "path": "weights"}},
                          {"sampler": 0, "target": {"node": 1, "path": "nonsense"}}]}
    s, _, _ = animated_box(tmp_path, extra=extra)
    assert s.animations == []
    text = " ".join(s.warnings)
    assert "node 99" in text and "sampler 5" in text and "weight" in text and "nonsense" in text


def test_bad_key_data_is_a_warning_not_an_error(tmp_path):
    s, _, _ = animated_box(tmp_path, keys=[[0, 0, 0], [float("nan"), 0, 0], [1, 1, 1]])
    assert s.animations == [] and any("NaN" in w for w in s.warnings)


def test_the_milk_truck_turns_its_wheels():
    s = load_scene(MODELS / "CesiumMilkTruck.glb")
    assert len(s.animations) == 1 and len(s.animations[0].channels) == 2
    p = pose(s, 0, s.animations[0].duration / 4)
    moved = [not np.allclose(a.transform, b.transform) for a, b in zip(s.items, p.items)]
    assert sum(moved) == 2                                    # the two wheel axles only
    for a, b in zip(s.items, p.items):                        # wheels turn about their axis
        assert np.allclose(a.transform[:3, 3], b.transform[:3, 3], atol=1e-9)


def test_sprite_sheet_plays_the_animation(tmp_path, pipeline):
    from pixelview.sprites import render as sprites
    from pixelview.sprites.export.json_atlas import to_json

    s = load_scene(MODELS / "CesiumMilkTruck.glb")
    pipeline.set_scene(s)
    p = (ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
         .set("sprites", directions=2, sprite_size=32, frames=4))
    sheet = sprites.render_sheet(pipeline, p, name="truck")
    S = 32
    assert sheet.image.shape == (4 * S, 2 * S, 4)
    rows = [sheet.image[r * S:(r + 1) * S, :S] for r in range(4)]
    assert all(not np.array_equal(rows[0], r) for r in rows[1:]), "the frames must differ"
    atlas = to_json(sheet)
    tags = atlas["meta"]["frameTags"]
    assert [(t["from"], t["to"]) for t in tags] == [(0, 3), (4, 7)]
    # a quarter of the 1.25 s loop each: 312.5 ms, the running sum rounded (313, 625, 938, 1250)
    assert [f["duration"] for f in atlas["frames"].values()] == [313, 312, 313, 312] * 2
    assert atlas["meta"]["pixelview"]["frames"] == 4
    # the pose is put back: a render after the sheet is the rest pose
    rest = pipeline.render(p.set("output", size=(64, 64))).final_rgba8()
    pipeline.set_scene(s)
    again = pipeline.render(p.set("output", size=(64, 64))).final_rgba8()
    assert np.array_equal(rest, again)
    # stills when asked
    still = sprites.render_sheet(pipeline, p.set("sprites", animation=-1), name="truck")
    assert still.image.shape == (S, 2 * S, 4)


def _animated_scenes():
    from pixelview.bench.animation_rows import skinned_tube

    yield "tube (a 128-deep chain)", skinned_tube(rings=40, segments=6)
    root = MODELS / "animated"
    for p in sorted(root.glob("*/*")) if root.is_dir() else []:
        if p.suffix in (".gltf", ".glb") and "validator" not in p.parts[-2]:
            yield p.name, load_scene(p)


def test_world_matrices_match_the_reference_node_by_node():
    """The world matrices composed by pointer jumping over the scene's tables (a ``Poser``'s
    ``pose_tables.PoseTables``, made once) equal the reference's node-by-node recursion
    (``reference.skinning.node_worlds``) to float64 round-off, on a 128-deep chain and on every
    animated test model, at several times, and stay valid when the scene is posed again."""
    from pixelview.reference.skinning import node_worlds
    from pixelview.scene.animation import Poser

    for name, scene in _animated_scenes():
        poser = Poser(scene)
        clips = scene.animations or [None]
        for anim in clips:
            d = 0.0 if anim is None else anim.duration
            for f in (0.0, 0.41, 1.0):
                got = poser.world_matrices(anim, f * d)
                assert got.keys() == world_matrices(scene, anim, f * d).keys()
                ref, _ = node_worlds(scene, anim, f * d)
                assert got.keys() <= ref.keys(), name
                for n, m in got.items():
                    scale = max(1.0, float(np.abs(ref[n]).max()))
                    assert np.abs(m - ref[n]).max() <= 1e-12 * scale, (name, n, f)
        assert poser.tables.valid_for(scene)


def _naive_world(scene, anim, t) -> dict:
    """Node by node, parents first: world = parent's world @ (fixed matrix, or the TRS with the
    clip's channels sampled at t) -- the composition ``PoseTables.world`` must give."""
    from pixelview.scene.animation import trs_matrix

    trs = {n: {"translation": nd.translation, "rotation": nd.rotation, "scale": nd.scale}
           for n, nd in scene.nodes.items()}
    for ch in anim.channels:
        if ch.path != "weights" and ch.node in trs:
            trs[ch.node][ch.path] = sample(ch, t)
    out = {}
    for n in scene.node_order:
        nd = scene.nodes[n]
        local = nd.matrix if nd.matrix is not None else trs_matrix(**{
            "t": trs[n]["translation"], "r": trs[n]["rotation"], "s": trs[n]["scale"]})
        out[n] = (out[nd.parent] if nd.parent in out else np.eye(4)) @ local
    return out


@pytest.mark.parametrize("name", ["lumberjack/lumberjack.glb", "greenman/greenman.glb",
                                  "RiggedSimple/RiggedSimple.glb"])
def test_world_matrices_are_the_node_by_node_composition(name):
    """Issue 23 item 3: only the nodes a clip moves are composed per time (the others keep
    the rest pose's matrices, made once); every node's world matrix is still its parent's
    times its local one at every time, for every clip."""
    path = MODELS / "animated" / name
    scene = load_scene(path)
    assert scene.animations
    for anim in scene.animations:
        for t in np.linspace(0.0, anim.duration, 5):
            got = world_matrices(scene, anim, float(t))
            want = _naive_world(scene, anim, float(t))
            for n in scene.node_order:
                assert np.allclose(got[n], want[n], rtol=0, atol=1e-9 * max(
                    1.0, float(np.abs(want[n]).max()))), (anim.name, t, n)
