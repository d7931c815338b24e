"""Load limits (issue 14, bounded input): past each limit a one-line error within 2 s that names
the limit and the flag that raises it; below it the model loads. The big files are sparse
(``truncate``): they cost no disk and their zeros read at memory speed.

Times measured on the 2-core development machine (load average 7): every refusal below takes
under 1 ms in ``load_scene`` (the 300 MB file is never read: its first 64 KiB are enough); the
bound asserted is the issue's 2 s. The CLI's bound (10 s) is for the whole process, whose
imports and start take about 2 s on that loaded machine.
"""

from __future__ import annotations

import struct
import time

import numpy as np
import pytest

from loader_util import GltfBuilder, cube, model, png_claiming
from pixelview.errors import LoadError
from pixelview.scene.readers.limits import LoadLimits
from pixelview.scene.readers.load import load_scene
from pixelview.testing.cli import run_cli


def refused(path, *words, limits=None, bound=2.0) -> str:
    t0 = time.perf_counter()
    with pytest.raises(LoadError) as e:
        load_scene(path, limits)
    took = time.perf_counter() - t0
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)
    assert took < bound, (took, msg)
    return msg


def sparse(path, size: int, head: bytes = b""):
    with open(path, "wb") as f:
        f.write(head)
        f.truncate(size)
    return path


@pytest.mark.parametrize("ext", [".obj", ".ply", ".stl", ".glb", ".gltf"])
def test_300_mb_of_zeros_is_refused_at_once(tmp_path, ext):
    p = sparse(tmp_path / f"zeros{ext}", 300 * 2**20)
    refused(p, f"zeros{ext}: ")


def test_300_mb_of_zeros_named_obj_on_the_command_line(tmp_path):
    p = sparse(tmp_path / "zeros.obj", 300 * 2**20)
    t0 = time.perf_counter()
    r = run_cli("render", p, "-o", tmp_path / "z.png")
    took = time.perf_counter() - t0
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "pixelview: error: zeros.obj: not an OBJ text file (binary data: 65,536 NUL bytes in "
        "its first 65,536)"]
    assert took < 10.0, took


def test_file_size_limit_names_the_flag(tmp_path, cube_obj):
    p = sparse(tmp_path / "big.obj", 3 * 2**30, b"v 0 0 0\n")
    refused(p, "file of 3,072 MiB, over the limit of 2,048 MiB (--max-file-mb raises it)")
    small = tmp_path / "cube.obj"
    small.write_text(cube_obj + "#" * 2**20 + "\n")
    refused(small, "over the limit of 1 MiB (--max-file-mb", limits=LoadLimits(file_mb=1))
    r = run_cli("render", small, "-o", tmp_path / "c.png", "--max-file-mb", "1")
    assert r.returncode == 2 and "--max-file-mb raises it" in r.stderr
    r = run_cli("render", small, "-o", tmp_path / "c.png", "--max-file-mb", "2",
                "--size", "64x48")
    assert r.returncode == 0, r.stderr


def test_vertex_and_triangle_limits_obj(tmp_path, cube_obj):
    p = tmp_path / "cube.obj"
    p.write_text(cube_obj)
    refused(p, "8 vertices, over the limit of 7 (--max-vertices raises it)",
            limits=LoadLimits(vertices=7))
    refused(p, "over the limit of 5 (--max-triangles raises it)",
            limits=LoadLimits(triangles=5))
    assert load_scene(p, LoadLimits(vertices=8, triangles=12)).triangle_count == 12
    r = run_cli("render", p, "-o", tmp_path / "c.png", "--max-triangles", "5")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1].endswith("(--max-triangles raises it)")


def test_huge_counts_in_headers_are_refused_before_parsing(tmp_path):
    """A PLY header and a binary STL header claiming a billion elements, in small files: the
    default limits refuse them from the header alone."""
    ply = tmp_path / "claims.ply"
    ply.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n"
                    b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
                    b"property list uchar int vertex_indices\nend_header\n" + b"\0" * 100)
    refused(ply, "1,000,000,000 vertices, over the limit of 50,000,000 (--max-vertices")
    stl = tmp_path / "claims.stl"
    stl.write_bytes(b"\0" * 80 + struct.pack("<I", 10**9) + b"\0" * 100)
    refused(stl, "1,000,000,000 triangles, over the limit of 50,000,000 (--max-triangles")


def test_decoded_gltf_counts_are_limited(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    m = b.mesh(v, f)
    for _ in range(3):
        b.node(m)                        # instances share their arrays: counted once
    p = b.write_glb(tmp_path / "cube.glb")
    assert load_scene(p, LoadLimits(triangles=12)).triangle_count == 36
    refused(p, "12 triangles, over the limit of 11 (--max-triangles raises it)",
            limits=LoadLimits(triangles=11))


def test_texture_limit_names_the_flag(tmp_path):
    (tmp_path / "t.png").write_bytes(png_claiming(2048, 1024))       # 2 Mpx
    (tmp_path / "m.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd t.png\n")
    (tmp_path / "m.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\n"
        "f 1/1 2/2 3/3\n")
    s = load_scene(tmp_path / "m.obj", LoadLimits(texture_mpx=1))
    assert any("2048x1024" in w and "--max-texture-mpx raises it" in w for w in s.warnings)


def test_real_scans_pass_the_default_limits():
    for rel in ("bunny.ply", "igea.ply", "Spider_ascii.stl"):
        assert load_scene(model(rel)).triangle_count > 0


def test_bad_limit_values_are_one_line_errors(tmp_path, cube_obj):
    p = tmp_path / "cube.obj"
    p.write_text(cube_obj)
    for bad in ("0", "-3", "lots"):
        r = run_cli("render", p, "-o", tmp_path / "c.png", "--max-vertices", bad)
        assert r.returncode == 2
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("pixelview: error: argument "
                                                       "--max-vertices"), r.stderr


def test_viewer_load_shows_progress_and_can_be_cancelled(headless_viewer, tmp_path, cube_obj):
    """A big OBJ (a 1.6M-triangle grid, several seconds of parsing here): the loading banner
    names the phase, Esc cancels it (the model stays, the viewer says so), and a second drop
    during a load cancels the first and loads the second."""
    from loader_util import wavy_grid

    v, f = wavy_grid(801, 601)
    big = tmp_path / "big.obj"
    with open(big, "w") as fh:
        fh.write("".join(f"v {a:.5f} {b:.5f} {c:.5f}\n" for a, b, c in v.tolist()))
        fh.write("".join(f"f {a} {b} {c}\n" for a, b, c in (f + 1).tolist()))
    cube = tmp_path / "cube.obj"
    cube.write_text(cube_obj)
    view = headless_viewer(size=(320, 200))
    view.core.drop([cube])
    view.core.loader.wait()
    view.frame()
    assert view.core.model == str(cube)

    view.core.drop([big])
    deadline = time.perf_counter() + 60
    while view.core.loader.progress in ("", "starting") and time.perf_counter() < deadline:
        time.sleep(0.01)
    assert view.core.loader.progress.split()[0] in ("reading", "parsing", "cleaning",
                                                    "normals")
    view.core.do("escape")                      # Esc during a load cancels it
    view.core.loader.wait()
    view.frame()
    assert view.core.model == str(cube) and not view.core.quit_requested
    assert "cancelled" in (view.core.state()["message"] or "")

    other = tmp_path / "other.obj"
    other.write_text(cube_obj)
    view.core.drop([big])                       # a second drop during a load: the newest wins
    view.core.drop([other])
    view.core.loader.wait()
    view.frame()                                # the cancelled result; 'other' starts
    view.core.loader.wait()
    view.frame()
    assert view.core.model == str(other) and view.core.error is None


def _chain_gltf(tmp_path, depth: int, width: int = 1):
    """A cube below ``depth`` plain nodes (a root is depth 1), and ``width`` - 1 more roots."""
    b = GltfBuilder()
    mesh = b.mesh(*cube())
    last = b.node(name="c0")
    for k in range(1, depth):
        child = b.node(mesh if k == depth - 1 else None, root=False, name=f"c{k}")
        b.tree["nodes"][last]["children"] = [child]
        last = child
    for k in range(width - 1):
        b.node(name=f"r{k}")
    return b.write_glb(tmp_path / f"chain{depth}x{width}.glb")


def test_node_depth_and_count_limits(tmp_path):
    """Issue 23 item 3: a node chain deeper than the limit and more nodes than the limit are
    refused while the node tree is walked (a 10,000-deep chain above a skinned mesh took 70 s
    to make a sheet of); at the limit the model loads."""
    assert len(load_scene(_chain_gltf(tmp_path, 1000)).items) == 1         # the default, 1,000
    refused(_chain_gltf(tmp_path, 1001),
            "a node chain 1,001 deep, over the limit of 1,000 (--max-node-depth raises it)")
    refused(_chain_gltf(tmp_path, 10_000), "(--max-node-depth raises it)")
    p = _chain_gltf(tmp_path, 5, width=8)
    refused(p, "12 nodes, over the limit of 11 (--max-nodes raises it)",
            limits=LoadLimits(nodes=11))
    assert len(load_scene(p, LoadLimits(nodes=12)).items) == 1
    b = GltfBuilder()                         # the default, 100,000: refused before the walk
    b.node(b.mesh(*cube()))
    b.tree["nodes"] += [{} for _ in range(100_000)]
    refused(b.write_glb(tmp_path / "many.glb"),
            "100,001 nodes, over the limit of 100,000 (--max-nodes raises it)")
    r = run_cli("render", _chain_gltf(tmp_path, 30), "-o", tmp_path / "c.png",
                "--max-node-depth", "20")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "pixelview: error: chain30x1.glb: a node chain 21 deep, over the limit of 20 "
        "(--max-node-depth raises it)"]


def test_sheet_frame_limit(tmp_path):
    """A clip whose last key is at 1e9 s asked ``sprites --fps 4`` for 4e9 frames (a
    MemoryError); refused in one line when the clips are planned, before any pose."""
    from test_skinning import bar

    p = bar(tmp_path, times=(0.0, 1e9), name="long.glb")
    t0 = time.perf_counter()
    r = run_cli("sprites", p, "-o", tmp_path / "s.png", "--fps", "4")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "pixelview: error: sprites: 4,000,000,000 frames to render (the longest clip, 'bend', "
        "lasts 1e+09 s), over the limit of 4,096 (--max-sheet-frames raises it)"]
    assert time.perf_counter() - t0 < 20
    ok = bar(tmp_path, times=(0.0, 2.0), name="short.glb")          # 8 frames at 4 fps
    r = run_cli("sprites", ok, "-o", tmp_path / "s.png", "--fps", "4", "--max-sheet-frames", "7",
                "--directions", "1", "--size", "16")
    assert r.returncode == 2 and "8 frames to render" in r.stderr
    r = run_cli("sprites", ok, "-o", tmp_path / "s.png", "--fps", "4", "--max-sheet-frames", "8",
                "--directions", "1", "--size", "16")
    assert r.returncode == 0, r.stderr
