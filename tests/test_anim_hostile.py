"""The animation path under hostile files (issue 23 item 3): the seven files that gave fully
transparent sprite sheets with exit 0 and no word now say, per mesh and clip, which frames
are degenerate and that the sheet shows nothing; no numpy warning on the way; a well-formed
clip gets neither warning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from pixelview.sprites import render as sprites
from pixelview.params import ChainParams
from pixelview.scene.readers.load import load_scene
from pixelview.testing.cli import run_cli

from loader_util import read_glb, write_glb
from test_skinning import bar, morph_tri


def _floats(path, accessor: int, fn):
    """The GLB at ``path`` with accessor ``accessor``'s float data replaced by ``fn(data)``."""
    tree, binary = read_glb(path)
    acc = tree["accessors"][accessor]
    view = tree["bufferViews"][acc["bufferView"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    data = bytearray(binary)
    a = np.frombuffer(data, np.float32, view["byteLength"] // 4, start).copy()
    data[start:start + a.nbytes] = np.asarray(fn(a), np.float32).tobytes()
    return write_glb(path, tree, bytes(data))


def _ibm(path, fn):
    tree, _ = read_glb(path)
    return _floats(path, tree["skins"][0]["inverseBindMatrices"], fn)


def _node(k, **fields):
    return lambda tree: tree["nodes"][k].update(fields)


def _no_ibm_data(tree):          # an accessor without a bufferView is zeros: every IBM zero
    del tree["accessors"][tree["skins"][0]["inverseBindMatrices"]]["bufferView"]


def _rot_1e30(a):
    m = a.reshape(-1, 4, 4).copy()               # column-major: [c][r]; the linear part x 1e30
    m[:, :3, :3] *= 1e30
    return m


HOSTILE = {
    "ibm_zero": lambda d: bar(d, edit=_no_ibm_data, name="ibm_zero.glb"),
    "joint_scale_0": lambda d: bar(d, edit=_node(0, scale=[0, 0, 0]), name="s0.glb"),
    "joint_scale_1e30": lambda d: bar(d, edit=_node(0, scale=[1e30] * 3), name="s30.glb"),
    "joint_translation_1e30": lambda d: bar(d, edit=_node(0, translation=[1e30, 0, 0]),
                                            name="t30.glb"),
    "ibm_rotation_1e30": lambda d: _ibm(bar(d, name="r30.glb"), _rot_1e30),
    "morph_deltas_1e30": lambda d: _floats(_morph(d, "d30.glb"), 1, lambda a: a * 0 + 1e30),
    "morph_weights_1e30": lambda d: _weights(_morph(d, "w30.glb")),
}


def _morph(d, name):
    morph_tri(d, name=name)
    return d / name


def _weights(path):
    tree, binary = read_glb(path)
    tree["meshes"][0]["weights"] = [1e30, 1e30]
    out = tree["animations"][0]["samplers"][0]["output"]
    return _floats(write_glb(path, tree, binary), out, lambda a: a * 0 + 1e30)


def sheet_params():
    return (ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
            .set("sprites", directions=2, sprite_size=24, fps=4.0))


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_a_degenerate_pose_is_named_and_an_empty_sheet_says_so(pipeline, tmp_path, case):
    scene = load_scene(HOSTILE[case](tmp_path))
    pipeline.set_scene(scene)
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # a numpy RuntimeWarning fails the test
        sheet = sprites.render_sheet(pipeline, sheet_params(), name=case)
    assert not sheet.layers["color"][..., 3].any()            # the sheet is indeed empty
    mesh = scene.items[0].name
    posed = [w for w in sheet.warnings if w.startswith(f"mesh '{mesh}': pose")]
    assert len(posed) == 1, sheet.warnings
    assert any(k in posed[0] for k in ("collapsed to nothing", "beyond the coordinate range",
                                       "non-finite")), posed
    assert "frames of clip '" in posed[0] and "(first: frame " in posed[0], posed
    assert any(w.startswith("the sheet shows nothing of the model: all ") for w in
               sheet.warnings), sheet.warnings


def test_a_good_clip_gets_no_such_warning(pipeline, tmp_path):
    pipeline.set_scene(load_scene(bar(tmp_path)))
    sheet = sprites.render_sheet(pipeline, sheet_params(), name="bar")
    assert sheet.layers["color"][..., 3].any()
    assert not [w for w in sheet.warnings if "pose" in w or "shows nothing" in w]


def test_the_command_line_warns_in_pixelview_lines_only(tmp_path):
    """``sprites`` on two of the files: exit 0, and stderr holds only ``pixelview:`` lines
    (no RuntimeWarning from the camera's look_at, which a zero or NaN vector used to raise)."""
    for case in ("joint_scale_0", "morph_weights_1e30"):
        p = HOSTILE[case](tmp_path)
        r = run_cli("sprites", p, "-o", tmp_path / f"{case}.png", "--fps", "4", "--size", "24",
                    "--directions", "2")
        assert r.returncode == 0, r.stderr
        lines = r.stderr.strip().splitlines()
        assert lines and all(ln.startswith("pixelview: warning: ") for ln in lines), lines
        assert any("the sheet shows nothing of the model" in ln for ln in lines), lines


def test_a_mesh_node_among_its_own_joints_and_an_empty_morph_target_are_warned(tmp_path):
    def own_joint(tree):
        tree["skins"][0]["joints"].append(2)          # node 2 draws the skinned mesh
        acc = tree["accessors"][tree["skins"][0]["inverseBindMatrices"]]
        del acc["bufferView"]                          # zeros, of the new count
        acc["count"] = 3
    s = load_scene(bar(tmp_path, edit=own_joint, name="own.glb"))
    assert any("node 'skinned' is a joint of its own skin 0" in w for w in s.warnings), \
        s.warnings
    assert not any("own skin" in w for w in load_scene(bar(tmp_path)).warnings)

    p = _morph(tmp_path, "empty.glb")
    tree, binary = read_glb(p)
    tree["meshes"][0]["primitives"][0]["targets"][1] = {}
    s = load_scene(write_glb(p, tree, binary))
    assert any("morph target 1 is empty (no POSITION or NORMAL deltas): it moves nothing" in w
               for w in s.warnings), s.warnings
    assert len(s.items) == 1 and s.items[0].morph is not None
