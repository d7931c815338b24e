"""Skins and morph targets in the loader and the posing (docs/animation.md): the formats the
issue lists (joints as ubyte / ushort, weights as float or normalised ubyte / ushort, two
influence sets, no inverseBindMatrices, several skins, sparse morph deltas, mesh / node
weights, weights channels with every interpolation), and every bad-input case: a one-line
warning naming the item and a fallback, never a NaN vertex (CPU pose and GPU capture)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pixelview.errors import LoadError
from pixelview.reference.skinning import posed_item
from pixelview.scene.animation import clip_bounds, deform, fps_times, pose
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS, GltfBuilder

# a bar of 3 x 2 quads along x (0..2), two joints: the root at x = 0, the elbow at x = 1
XS = np.array([0.0, 0.0, 1.0, 1.0, 2.0, 2.0])
BAR = np.c_[XS, [0, 0.2] * 3, np.zeros(6)].astype(np.float32)
BAR_IDX = np.array([[0, 2, 3], [0, 3, 1], [2, 4, 5], [2, 5, 3]])


def bar(tmp_path, joints=None, weights=None, jtype=5123, wtype=5126, sets=1, ibm=True,
        anim=True, edit=None, name="bar.glb", times=(0.0, 1.0), second_skin=False):
    """A skinned bar; the elbow turns 90 degrees about z over 1 s. ``edit(tree)`` breaks it."""
    b = GltfBuilder()
    if joints is None:
        joints = np.array([[0, 1, 0, 0]] * 6)
    if weights is None:
        w1 = np.clip(XS - 0.5, 0, 1)
        weights = np.c_[1 - w1, w1, np.zeros(6), np.zeros(6)]
    attrs = {}
    for k in range(sets):
        attrs[f"JOINTS_{k}"] = b.accessor(np.asarray(joints)[:, 4 * k:4 * k + 4], ctype=jtype)
        wk = np.asarray(weights, np.float64)[:, 4 * k:4 * k + 4]
        if wtype != 5126:
            wk = np.rint(wk * (255 if wtype == 5121 else 65535))
        attrs[f"WEIGHTS_{k}"] = b.accessor(wk, ctype=wtype, normalized=wtype != 5126)
    mesh = b.mesh(BAR, BAR_IDX, normals=np.tile([0, 0, 1.0], (6, 1)), attributes=attrs)
    root = b.node(name="root", children=[1])
    b.node(name="elbow", root=False, translation=[1.0, 0, 0])
    b.node(mesh, name="skinned", skin=0, translation=[50.0, 0, 0])   # ignored per the spec
    skin = {"joints": [root, 1]}
    if ibm:
        inv = np.tile(np.eye(4), (2, 1, 1))
        inv[1, 0, 3] = -1.0                                  # the elbow's bind at x = 1
        skin["inverseBindMatrices"] = b.accessor(inv.transpose(0, 2, 1).reshape(2, 16),
                                                 atype="MAT4")
    b.tree["skins"] = [skin]
    if second_skin:     # the same mesh again, bound to the same joints without inverse binds
        b.node(mesh, name="skinned again", skin=1)
        b.tree["skins"].append({"joints": [root, 1]})
    if anim:
        s = math.sin(math.pi / 4)
        times = b.accessor(np.array(times, np.float32))
        rot = b.accessor(np.array([[0, 0, 0, 1], [0, 0, s, s]], np.float32))
        b.tree["animations"] = [{"name": "bend", "samplers": [{"input": times, "output": rot}],
                                 "channels": [{"sampler": 0,
                                               "target": {"node": 1, "path": "rotation"}}]}]
    tree = b._finish()
    if edit:
        edit(tree)
    return b.write_glb(tmp_path / name, tree)


def posed(scene, t=1.0, anim=0):
    return pose(scene, anim if scene.animations else None, t)


def tip(scene, t=1.0):
    p = deform(posed(scene, t).items[0])
    return p[np.argmax(XS[:len(p)] if len(p) == 6 else p[:, 0])]


def assert_finite_everywhere(scene, pipeline=None):
    for a in (range(len(scene.animations)) or [None]):
        for t in (0.0, 0.5, 1.0):
            ps = pose(scene, a, t)
            for it in ps.items:
                assert np.isfinite(deform(it)).all()
            if pipeline is not None:
                pipeline.set_scene(scene)
                pipeline.scene.pose(ps.items)
                for i in range(len(ps.items)):
                    gp, gn = pipeline.scene.capture(i, np.eye(4))
                    assert np.isfinite(gp).all() and np.isfinite(gn).all()


def test_the_bar_bends_and_its_node_transform_is_ignored(tmp_path, pipeline):
    s = load_scene(bar(tmp_path))
    assert not s.warnings and s.items[0].skin.influences == 4
    rest = deform(s.items[0])
    assert np.allclose(rest, BAR, atol=1e-6)                 # not moved to x = 50
    bent = deform(posed(s).items[0])
    assert np.allclose(bent[4], [1.0, 1.0, 0.0], atol=1e-6)  # the tip turned up about the elbow
    pipeline.set_scene(s)
    pipeline.scene.pose(posed(s).items)
    gp, gn = pipeline.scene.capture(0, np.eye(4))
    rp, rn = posed_item(s, s.items[0], s.animations[0], 1.0)
    assert np.abs(gp - rp).max() < 1e-5 and np.abs(gp - bent).max() < 1e-5
    assert np.allclose(gn / np.linalg.norm(gn, axis=1, keepdims=True), rn, atol=1e-5)


@pytest.mark.parametrize("jtype,wtype", [(5121, 5126), (5123, 5121), (5121, 5123)])
def test_joint_and_weight_component_types(tmp_path, jtype, wtype):
    s = load_scene(bar(tmp_path, jtype=jtype, wtype=wtype))
    assert np.allclose(deform(posed(s).items[0])[4], [1.0, 1.0, 0.0], atol=2e-3)


def test_eight_influences_and_identity_inverse_bind(tmp_path):
    joints = np.array([[0, 1, 0, 1, 0, 1, 0, 1]] * 6)
    w = np.clip(XS - 0.5, 0, 1)[:, None] / 4
    weights = np.c_[np.tile(np.c_[(0.25 - w), w], (1, 4))]
    s = load_scene(bar(tmp_path, joints=joints, weights=weights, sets=2))
    assert s.items[0].skin.influences == 8
    assert np.allclose(deform(posed(s).items[0])[4], [1.0, 1.0, 0.0], atol=1e-6)
    s = load_scene(bar(tmp_path, ibm=False, name="noibm.glb"))
    assert not s.warnings
    # without inverse bind matrices the elbow's bind is the identity: the tip (all elbow) is
    # carried one unit along x at rest
    assert np.isclose(deform(pose(s, None, 0).items[0])[4, 0], 3.0)


def test_quad_skin_keeps_the_8_largest_of_12_slots():
    s = load_scene(MODELS / "animated" / "simple_skin" / "quad_skin.glb")
    sw = s.items[0].skin
    assert sw.influences == 8
    assert np.allclose(sw.weights.sum(axis=1), 1, atol=1e-6)
    assert any("8 largest" in w for w in s.warnings)


@pytest.mark.parametrize("case,expect", [
    ("joint_out_of_range", "beyond the skin's 2 joints"),
    ("nan_weight", "NaN or negative"),
    ("negative_weight", "NaN or negative"),
    ("sum_not_one", "renormalised"),
    ("all_zero", "all-zero weights stay in the bind pose"),
])
def test_bad_influences_are_repaired(tmp_path, pipeline, case, expect):
    joints = np.array([[0, 1, 0, 0]] * 6)
    w1 = np.clip(XS - 0.5, 0, 1)
    weights = np.c_[1 - w1, w1, np.zeros(6), np.zeros(6)]
    if case == "joint_out_of_range":
        joints[4] = [0, 7, 0, 0]
    elif case == "nan_weight":
        weights[4, 1] = np.nan
    elif case == "negative_weight":
        weights[4] = [1.5, -0.5, 0, 0]
    elif case == "sum_not_one":
        weights[4] = [0.5, 1.5, 0, 0]
    elif case == "all_zero":
        weights[4] = 0.0
    s = load_scene(bar(tmp_path, joints=joints, weights=weights))
    assert any(expect in w and "skin 0" in w for w in s.warnings), s.warnings
    sw = s.items[0].skin
    assert np.isfinite(sw.weights).all() and (sw.weights >= 0).all()
    assert np.allclose(sw.weights.sum(axis=1), 1.0, atol=1e-6)
    assert_finite_everywhere(s, pipeline)
    if case == "all_zero":                                   # stays where the file put it
        assert np.allclose(deform(posed(s).items[0])[4], BAR[4], atol=1e-6)


def _two_primitives(tree):
    """The bar's primitive as two of one mesh, with two materials (two draw items): the first
    reads influence set 0, the second set 1 as its only set."""
    prim = tree["meshes"][0]["primitives"][0]
    at = prim["attributes"]
    first = {k: v for k, v in at.items() if not k.endswith("_1")}
    second = {**first, "JOINTS_0": at["JOINTS_1"], "WEIGHTS_0": at["WEIGHTS_1"]}
    tree["materials"] = [{"name": "left"}, {"name": "right"}]
    tree["meshes"][0]["primitives"] = [{**prim, "attributes": first, "material": 0},
                                       {**prim, "attributes": second, "material": 1}]


def test_a_mesh_repair_is_warned_once_per_mesh_not_per_primitive(tmp_path):
    w1 = np.clip(XS - 0.5, 0, 1)
    good = np.c_[1 - w1, w1, np.zeros(6), np.zeros(6)]
    a, b = good.copy(), good.copy()
    a[4] = [0.5, 1.5, 0, 0]                                # 1 vertex off in the first
    b[[1, 4]] = [0.5, 1.5, 0, 0]                           # 2 in the second
    joints = np.tile([0, 1, 0, 0], (6, 2))
    s = load_scene(bar(tmp_path, joints=joints, weights=np.c_[a, b], sets=2,
                       edit=_two_primitives))
    assert len(s.items) == 2 and all(it.skin is not None for it in s.items)
    renorm = [w for w in s.warnings if "renormalised" in w]
    assert renorm == ["mesh 'mesh 0' (skin 0): weights of 3 vertices do not sum to 1; "
                      "renormalised"], s.warnings               # the mesh's 1 + 2, said once
    for it in s.items:
        assert np.allclose(it.skin.weights.sum(axis=1), 1.0, atol=1e-6)


def _ibm_count(tree):
    tree["accessors"][tree["skins"][0]["inverseBindMatrices"]]["count"] = 1


def _joint_outside(tree):
    tree["nodes"].append({"name": "stray"})
    tree["skins"][0]["joints"] = [0, len(tree["nodes"]) - 1]


def _cycle(tree):
    tree["nodes"][1]["children"] = [0]


def _times_down(tree):
    tree["animations"][0]["samplers"][0]["input"] = tree["animations"][0]["samplers"][0]["output"]


def _joints_float(tree):
    prim = tree["meshes"][0]["primitives"][0]
    prim["attributes"]["JOINTS_0"] = prim["attributes"]["WEIGHTS_0"]


def _skeleton_bad(tree):
    tree["skins"][0]["skeleton"] = 99


@pytest.mark.parametrize("edit,expect", [
    (_ibm_count, "1 inverseBindMatrices for 2 joints"),
    (_joint_outside, "not in the scene"),
    (_cycle, "reached twice"),
    (_times_down, "channel 0"),
    (_joints_float, "JOINTS_0"),
    (_skeleton_bad, "skeleton 99"),
])
def test_broken_skins_are_warned_with_a_fallback(tmp_path, pipeline, edit, expect):
    s = load_scene(bar(tmp_path, edit=edit))
    assert any(expect in w for w in s.warnings), s.warnings
    assert all("\n" not in w for w in s.warnings)
    assert_finite_everywhere(s, pipeline)


def test_a_file_with_only_points_is_a_one_line_error():
    p = MODELS / "animated" / "validator_joints_weights_complex" / "joints_weights_complex.gltf"
    with pytest.raises(LoadError) as e:
        load_scene(p)
    assert "points" in str(e.value) and "\n" not in str(e.value)


# -- morph targets ---------------------------------------------------------------------------

TRI = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)


def morph_tri(tmp_path, interpolation="LINEAR", node_weights=None, mesh_weights=(0.25, 0.0),
              sparse=False, prims=1, counts=None, name="m.glb"):
    b = GltfBuilder()
    d0 = np.array([[0, 0, 1], [0, 0, 1], [0, 0, 1]], np.float32)
    d1 = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0]], np.float32)
    targets = [{"POSITION": b.accessor(d0)}]
    if sparse:     # only vertex 1 moves: no bufferView, one sparse value
        idx = b.view(np.array([1], np.uint16).tobytes())
        val = b.view(np.array([[1, 0, 0]], np.float32).tobytes())
        b.tree["accessors"].append({"componentType": 5126, "type": "VEC3", "count": 3,
                                    "sparse": {"count": 1,
                                               "indices": {"bufferView": idx,
                                                           "componentType": 5123},
                                               "values": {"bufferView": val}}})
        targets.append({"POSITION": len(b.tree["accessors"]) - 1})
    else:
        targets.append({"POSITION": b.accessor(d1)})
    m = b.mesh(TRI, [[0, 1, 2]], targets=targets)
    mesh = b.tree["meshes"][m]
    for k in range(1, prims):
        prim = dict(mesh["primitives"][0])
        if counts:
            prim["targets"] = targets[:counts[k]]
        mesh["primitives"].append(prim)
    if mesh_weights is not None:
        mesh["weights"] = list(mesh_weights)
    fields = {} if node_weights is None else {"weights": list(node_weights)}
    b.node(m, name="tri", **fields)
    keys = np.array([[0, 0], [1, 0], [0, 1]], np.float32)
    if interpolation == "CUBICSPLINE":
        z = np.zeros_like(keys)
        keys = np.stack([z, keys, z], axis=1).reshape(-1, 2)
    times = b.accessor(np.array([0.0, 1.0, 2.0], np.float32))
    out = b.accessor(keys.ravel())
    b.tree["animations"] = [{"name": "w", "samplers": [{"input": times, "output": out,
                                                        "interpolation": interpolation}],
                             "channels": [{"sampler": 0,
                                           "target": {"node": 0, "path": "weights"}}]}]
    return load_scene(b.write_glb(tmp_path / name))


def test_mesh_weights_node_weights_and_sparse_deltas(tmp_path):
    s = morph_tri(tmp_path)
    assert np.allclose(deform(pose(s, None, 0).items[0])[:, 2], 0.25)   # mesh.weights
    s = morph_tri(tmp_path, node_weights=(0.5, 1.0), sparse=True)
    p = deform(pose(s, None, 0).items[0])
    assert np.allclose(p[:, 2], 0.5) and np.isclose(p[1, 0], 2.0)       # node.weights win
    assert np.isclose(deform(pose(s, 0, 2.0).items[0])[1, 0], 2.0)      # sparse target


@pytest.mark.parametrize("interp,at_half", [("LINEAR", 0.5), ("STEP", 0.0),
                                             ("CUBICSPLINE", 0.5)])
def test_weights_channels_interpolate(tmp_path, interp, at_half):
    s = morph_tri(tmp_path, interp)
    z = deform(pose(s, 0, 0.5).items[0])[:, 2]
    assert np.allclose(z, at_half), z
    if interp == "CUBICSPLINE":
        z = deform(pose(s, 0, 0.25).items[0])[:, 2]
        assert np.allclose(z, 3 * 0.25 ** 2 - 2 * 0.25 ** 3)


def test_morph_target_counts_that_differ_are_ignored(tmp_path):
    s = morph_tri(tmp_path, prims=2, counts=[2, 1])
    assert any("different morph target counts" in w for w in s.warnings)
    assert all(it.morph is None for it in s.items)


def test_bad_node_weights_fall_back_to_the_mesh(tmp_path):
    s = morph_tri(tmp_path, node_weights=(1.0,))
    assert any("'weights' is not 2 finite numbers" in w for w in s.warnings)
    assert np.allclose(s.items[0].morph.weights, [0.25, 0.0])


# -- clips ------------------------------------------------------------------------------------

def test_clip_bounds_cover_the_whole_clip_and_a_still_clip_is_seen(tmp_path):
    s = load_scene(bar(tmp_path))
    b, moved = clip_bounds(s, 0)
    assert b[1, 1] >= 1.0 - 1e-6 and moved > 0.5            # the tip reaches y = 1
    for t in np.linspace(0, 1, 7):
        for it in pose(s, 0, t).items:
            assert (it.posed_bounds[0] >= b[0] - 1e-9).all()
            assert (it.posed_bounds[1] <= b[1] + 1e-9).all()
    still = load_scene(bar(tmp_path, anim=False, name="still.glb",
                           edit=lambda t: t.update(animations=[{
                               "samplers": [{"input": 0, "output": 0}],
                               "channels": []}])))
    assert still.animations == []


def test_fps_times():
    from pixelview.scene.model import Animation
    a = Animation(name="walk", channels=[], duration=1.0)
    t = fps_times(a, 12)
    assert len(t) == 12 and t[0] == 0 and t[-1] < 1.0        # the loop does not repeat frame 0
    once = fps_times(a, 12, loop=False)
    assert len(once) == 13 and once[-1] == 1.0
    assert len(fps_times(Animation("x", [], 0.0), 12)) == 1


@pytest.mark.parametrize("times,expect", [((1.0, 0.0), "not finite and ascending"),
                                          ((0.0, float("nan")), "not finite and ascending")])
def test_sampler_times_that_fall_or_are_nan_skip_the_channel(tmp_path, times, expect):
    s = load_scene(bar(tmp_path, times=times))
    assert any(expect in w and "channel 0" in w for w in s.warnings), s.warnings
    assert s.animations == []
    assert np.isfinite(deform(s.items[0])).all()


def test_several_skins_on_one_mesh(tmp_path, pipeline):
    s = load_scene(bar(tmp_path, second_skin=True))
    assert sorted(it.skin.skin for it in s.items) == [0, 1] and len(s.skins) == 2
    ps = pose(s, 0, 1.0)
    a, b = (deform(it) for it in ps.items)
    assert not np.allclose(a, b)                         # the two binds differ
    pipeline.set_scene(s)
    pipeline.scene.pose(ps.items)
    for i, it in enumerate(s.items):
        gp, _ = pipeline.scene.capture(i, np.eye(4))
        rp, _ = posed_item(s, it, s.animations[0], 1.0)
        assert np.abs(gp - rp).max() < 1e-5
