"""The four findings of the render fuzz run (issue 15), each as its own regression test.

Time bounds are loose on purpose (>= 10x the time measured on the 2-core development machine,
noted beside each); they fail on the old behaviour, which took about 40 s for each of the first
two cases.
"""

from __future__ import annotations

import base64
import json
import time

import numpy as np
import pytest
from PIL import Image

from pixelview.gpu.context import GPU
from pixelview.scene.readers.load import load_scene
from pixelview.scene.mesh import MAX_COORDINATE
from pixelview.testing.cli import run_cli


def only_our_lines(stderr: str) -> list[str]:
    lines = stderr.strip().splitlines()
    assert all(ln.startswith("pixelview: ") for ln in lines), stderr
    assert "RuntimeWarning" not in stderr and "Traceback" not in stderr
    return lines


def nodes_gltf(path, n: int, translation=None) -> None:
    """One small triangle mesh instanced on ``n`` nodes (a 100-wide grid)."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    idx = np.array([0, 1, 2], np.uint16)
    blob = pos.tobytes() + idx.tobytes() + b"\0\0"
    uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": uri, "byteLength": len(blob)}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                           {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5123, "count": 3,
                          "type": "SCALAR"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
           "nodes": [{"mesh": 0, "name": f"n{i}",
                      "translation": translation(i) if translation else
                      [i % 100 * 1.5, i // 100 * 1.5, 0]} for i in range(n)],
           "scenes": [{"nodes": list(range(n))}], "scene": 0}
    path.write_text(json.dumps(doc))


# -- 1. clean-up linear in the number of GPU objects ----------------------------------------

def test_releasing_many_gpu_objects_is_linear():
    """20,000 buffers of one owner: released in 0.04 s here (list.remove per object took
    seconds and grew with the square of the count). Bound: 2 s."""
    gpu = GPU.headless()
    try:
        with gpu.activate():
            res = gpu.resources("many")
            for _ in range(20000):
                res.buffer(reserve=16)
            one = res.buffer(reserve=16)
            res.release(one)                  # releasing one object still works
            assert len(res) == 20000
            t0 = time.perf_counter()
            res.release()
            took = time.perf_counter() - t0
        assert len(res) == 0 and gpu.tracker.count == 0
        assert took < 2.0, took
    finally:
        gpu.release()


def test_twenty_thousand_nodes_render_and_clean_up_promptly(tmp_path):
    """The fuzz case itself: 20,000 instances of one mesh, rendered, then everything released.
    The clean-up took 0.36 s here (about 40 s before: it ran after the PNG was written, so the
    process seemed to hang on exit). Bound: 5 s for the clean-up; the CLI run must exit 0 with
    only our lines."""
    from pixelview import headless
    from pixelview.params import ChainParams

    path = tmp_path / "nodes.gltf"
    nodes_gltf(path, 20000)
    result = headless.render_file(path, ChainParams().set("output", size=(160, 90)))
    gpu = result.pipeline.gpu
    t0 = time.perf_counter()
    result.release()                      # the pipeline and (its own) context
    took = time.perf_counter() - t0
    assert gpu._released and gpu.tracker.count == 0
    assert took < 5.0, took
    r = run_cli("render", path, "-o", tmp_path / "n.png", "--size", "160x90")
    assert r.returncode == 0, r.stderr
    only_our_lines(r.stderr)


# -- 2. OBJ number clean-up in linear time ---------------------------------------------------

@pytest.mark.parametrize("token", ["1.#IND", "-1.#INF", "1.#QNAN"])
def test_msvc_token_beside_a_huge_digit_run_is_linear(tmp_path, token):
    """An MSVC NaN/Inf token and a coordinate of 100,000 digits: 0.013 s here (after the
    imports; about 40 s with the old patterns). Bound: 2 s. The token still reads as NaN/Inf."""
    path = tmp_path / "digits.obj"
    path.write_text(f"v {token} 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nv {'1' * 100000} 0 0\n"
                    "f 1 2 3\nf 2 3 4\nf 2 3 5\n")
    load_scene(path)                      # imports (trimesh) out of the timing
    t0 = time.perf_counter()
    scene = load_scene(path)
    took = time.perf_counter() - t0
    assert scene.triangle_count == 1
    assert any("NaN/Inf" in w for w in scene.warnings), scene.warnings
    assert took < 2.0, took


def test_msvc_tokens_still_parse(tmp_path):
    path = tmp_path / "msvc.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1.#INF 0 0\nv 1.#IND00 2 0\n"
                    "f 1 2 3\nf 1 2 4\nf 1 2 5\n")
    scene = load_scene(path)
    assert scene.triangle_count == 1
    assert "dropped 2 triangles touching 2 NaN/Inf vertices" in " ".join(scene.warnings)


# -- 3. coordinates beyond the float32 range: refused where they enter, never numpy's words --

@pytest.mark.parametrize("big", ["1e20", "3.4e38", "-1e13"])
def test_huge_coordinates_are_dropped_with_the_mesh_named(tmp_path, big):
    path = tmp_path / "huge.obj"
    path.write_text(f"v 0 0 0\nv 1 0 0\nv 0 1 0\nv {big} 0 0\nv 0 0 1\n"
                    "f 1 2 3\nf 1 2 5\nf 2 4 5\n")
    out = tmp_path / "huge.png"
    r = run_cli("render", path, "-o", out, "--size", "160x90")
    assert r.returncode == 0, r.stderr
    lines = only_our_lines(r.stderr)
    assert any("mesh 'geometry': dropped 1 triangles touching 1 vertices beyond the "
               f"coordinate range (|x| <= {MAX_COORDINATE:.0e}" in ln for ln in lines), lines
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert (np.abs(img - img[0, 0]).sum(axis=2) > 30).any()   # the rest of the model shows


def test_node_transform_beyond_the_range_skips_the_item(tmp_path):
    path = tmp_path / "far.gltf"
    nodes_gltf(path, 3, translation=lambda i: [1e20 if i == 2 else float(i), 0, 0])
    scene = load_scene(path)
    assert len(scene.items) == 2
    assert any("mesh" in w and "1e+20" in w and "skipped" in w for w in scene.warnings)
    r = run_cli("render", path, "-o", tmp_path / "far.png", "--size", "160x90")
    assert r.returncode == 0
    only_our_lines(r.stderr)


def test_every_item_out_of_range_is_a_load_error(tmp_path):
    path = tmp_path / "all.obj"
    path.write_text("v 1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\nf 1 2 3\n")
    r = run_cli("render", path, "-o", tmp_path / "all.png")
    assert r.returncode == 2
    lines = only_our_lines(r.stderr)
    assert lines[-1].startswith("pixelview: error: all.obj: nothing to render")
    assert "coordinate range" in lines[-1]


# -- 4. a frame showing nothing of the model says so -----------------------------------------

FAR_APART = ("v 0 0 0\nv 1 0 0\nv 0 1 0\n"
             "v 1e11 0 0\nv 100000000001 0 0\nv 1e11 1 0\nf 1 2 3\nf 4 5 6\n")


def test_blank_frame_is_a_warning_on_the_command_line(tmp_path):
    """Two unit triangles 1e11 apart: within the coordinate range, but framed together each is
    far below a pixel. The PNG is written (exit 0) and a warning says why it is blank."""
    path = tmp_path / "apart.obj"
    path.write_text(FAR_APART)
    out = tmp_path / "apart.png"
    r = run_cli("render", path, "-o", out, "--size", "160x90")
    assert r.returncode == 0, r.stderr
    lines = only_our_lines(r.stderr)
    assert any(ln.startswith("pixelview: warning: the frame shows nothing of the model "
                             "(2 triangles)") and "smaller than a pixel" in ln
               for ln in lines), lines
    img = np.asarray(Image.open(out).convert("RGB"))
    assert (img == img[0, 0]).all()           # it really is blank


def test_a_visible_model_gets_no_blank_warning(tmp_path, cube_obj):
    path = tmp_path / "cube.obj"
    path.write_text(cube_obj)
    r = run_cli("render", path, "-o", tmp_path / "cube.png", "--size", "160x90")
    assert r.returncode == 0
    assert "shows nothing" not in r.stderr


def test_blank_frame_is_said_in_the_viewer_banner(headless_viewer, tmp_path, cube_obj):
    v = headless_viewer(size=(320, 200))
    (tmp_path / "apart.obj").write_text(FAR_APART)
    (tmp_path / "cube.obj").write_text(cube_obj)
    v.core.drop([tmp_path / "apart.obj"])
    v.core.loader.wait()
    v.frame()
    assert v.core.model == str(tmp_path / "apart.obj")
    assert "the frame shows nothing of the model" in (v.core.state()["message"] or "")
    v.core.drop([tmp_path / "cube.obj"])
    v.core.loader.wait()
    v.frame()
    assert "shows nothing" not in (v.core.state()["message"] or "")
