"""Levels of detail (issue 13): a simplified level keeps the silhouette within its error bound on
the test models, levels carry the mesh's vertices, the choice has hysteresis, switching levels
over 1,000 zoom steps does not grow GPU memory, and the CLI flag reaches the chain."""

from __future__ import annotations

import math
import subprocess
import sys
import threading

import numpy as np
import pytest
from scipy import ndimage

from pixelview.params import ChainParams
from pixelview.chain.pipeline import Pipeline
from pixelview.scene import lod as L
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS

MODEL_FILES = ("igea.ply", "SheenCloth.glb", "bunny.ply")


@pytest.fixture(scope="module")
def scenes():
    out = {}
    for name in MODEL_FILES:
        path = MODELS / name
        if not path.exists():
            pytest.skip(f"test model {name} missing")
        out[name] = load_scene(path)
    return out


def _fast(size=(320, 180), P=2, **lod):
    p = ChainParams().set("output", size=size).set("pixelate", pixel_size=P)
    p = p.set("lighting", resolution="block")
    return p.set("lod", **lod) if lod else p


def _coverage(frame) -> np.ndarray:
    return frame.read("depth") > 0.0      # the block-grid G-buffer: one sample a block


def test_levels_keep_the_vertices_and_shrink(scenes):
    for name, scene in scenes.items():
        item = max(scene.items, key=lambda i: i.triangle_count)
        levels = L.build_levels(item.positions, item.indices, item.normals)
        assert levels[0].error == 0.0
        assert np.array_equal(levels[0].indices, item.indices)
        assert len(levels) >= 4, (name, [lv.triangle_count for lv in levels])
        n = item.positions.shape[0]
        for a, b in zip(levels, levels[1:]):
            assert b.error > a.error
            assert b.triangle_count <= L.MIN_GAIN * a.triangle_count
            assert b.indices.dtype == np.uint32 and int(b.indices.max()) < n
            # its own vertices: the ones it uses, once each, the same triangles over them
            assert np.array_equal(b.vertices[b.local], b.indices)
            assert np.array_equal(np.sort(b.vertices), np.unique(b.indices))


def test_the_normal_weight_reaches_the_simplifier(scenes):
    """The attribute metric through our declared C signature: the same bound keeps more
    triangles when the normals are weighed, both stay within it, and the indices are valid."""
    from pixelview.scene.simplify import simplify

    item = scenes["igea.ply"].items[0]
    bound = L.extent(item.positions) * L.FINEST * 16
    plain, e0 = simplify(item.indices, item.positions, bound)
    weighed, e1 = simplify(item.indices, item.positions, bound, item.normals, L.NORMAL_WEIGHT)
    assert 0 < plain.size < weighed.size < item.indices.size
    assert plain.size % 3 == 0 and weighed.size % 3 == 0
    assert 0.0 < e0 <= bound * 1.001 and 0.0 < e1 <= bound * 1.001
    assert int(weighed.max()) < item.positions.shape[0]


@pytest.mark.parametrize("bound", [0.5, 2.0])
def test_silhouette_within_the_error_bound(gpu, scenes, bound):
    """The coverage of the level the chain picks for ``bound`` blocks lies within the bound
    (plus the block a centre sample can fall either side of) of the full mesh's, both ways,
    from several directions."""
    pipe = Pipeline(gpu)
    try:
        for name, scene in scenes.items():
            pipe.set_scene(scene)
            for yaw, dist in ((35.0, 1.0), (150.0, 1.6), (-100.0, 0.8)):
                p = _fast().set("camera", yaw=yaw, distance=dist)
                full = _coverage(pipe.render(p.set("lod", mode="off")))
                f = pipe.render(p.set("lod", mode="on", error=bound))
                assert f.triangles_drawn < f.triangles, (name, yaw)   # a level was drawn
                simple = _coverage(f)
                r = math.ceil(bound) + 1
                grow = lambda m: ndimage.binary_dilation(m, np.ones((3, 3), bool), r)  # noqa
                assert not (simple & ~grow(full)).any(), (name, yaw, bound)
                assert not (full & ~grow(simple)).any(), (name, yaw, bound)
                changed = np.count_nonzero(simple != full) / max(1, np.count_nonzero(full))
                assert changed < 0.1 * bound + 0.05, (name, yaw, changed)
    finally:
        pipe.release()


def test_choice_has_hysteresis():
    errors = [0.0, 1.0, 2.0, 4.0, 8.0]
    # zooming in and out by 3 % around the point where level 2 reaches the bound
    current, switches = None, 0
    for i in range(200):
        per_unit = 0.25 * (1.03 if i % 2 else 0.97)       # level 2: 0.485 / 0.515 blocks
        k = L.choose(errors, per_unit, 0.5, current)
        switches += current is not None and k != current
        current = k
    assert switches <= 1
    assert L.choose(errors, 0.26, 0.5, None) == 1          # 2 x 0.26 > 0.5: level 1
    assert L.choose(errors, 0.26, 0.5, 3) == 1             # too coarse: finer at once
    assert L.choose(errors, 0.1, 0.5, None) == 3           # 4 x 0.1 <= 0.5
    assert L.choose(errors, 0.1, 0.5, 2) == 2              # but 0.4 > 0.7 x 0.5: stays
    assert L.choose(errors, 0.05, 0.5, 1) == 3             # 0.2 <= 0.35: coarser
    # a mesh with fewer triangles than blocks is drawn whole
    assert L.choose(errors, 0.05, 0.5, None, triangles=100, area=1000.0) == 0


def test_levels_are_built_off_the_calling_thread_and_cached(scenes, monkeypatch):
    item = scenes["bunny.ply"].items[0]
    positions = item.positions * np.float32(1.5)     # new content: not in the cache yet
    seen = []
    build = L.build_levels

    def spy(*a):
        seen.append(threading.current_thread().name)
        return build(*a)
    monkeypatch.setattr(L, "build_levels", spy)
    builder = L.LevelBuilder()
    fut = builder.submit(positions, item.indices)
    levels = fut.result(60)
    assert seen and seen[0] != threading.current_thread().name and seen[0].startswith("lod")
    assert builder.submit(positions.copy(), item.indices.copy()) is fut   # by content
    assert fut.result() is levels and len(seen) == 1


def test_viewer_draws_the_full_mesh_until_the_levels_are_built(gpu, scenes):
    pipe = Pipeline(gpu)
    try:
        pipe.lod_wait = False
        pipe.set_scene(scenes["igea.ply"])
        f = pipe.render(_fast(mode="auto"))
        lod = pipe.scene.lod
        assert f.triangles_drawn == f.triangles or lod.ready
        lod.wait(120)
        f = pipe.render(_fast(mode="auto"))
        assert f.triangles_drawn < f.triangles / 4
        # the paper path stays on the full mesh in 'auto'
        p = ChainParams().set("output", size=(320, 180)).set("lod", mode="auto")
        assert pipe.render(p).triangles_drawn == f.triangles
    finally:
        pipe.release()


def test_thousand_zoom_steps_do_not_leak_gpu_memory(gpu, scenes):
    pipe = Pipeline(gpu)
    try:
        pipe.set_scene(scenes["SheenCloth.glb"])
        base = _fast(size=(160, 90), mode="on", error=0.5)
        pipe.render(base.set("lod", mode="off"))
        before = gpu.tracker.bytes                  # the chain and the scene, no levels
        steps = 1000                                # four zoom cycles, 1/6 .. 6 x the distance
        zoom = np.exp(np.sin(np.linspace(0.0, 8 * np.pi, steps)) * np.log(6.0))
        drawn, bytes_, objects = set(), [], []
        for z in zoom:
            f = pipe.render(base.set("camera", distance=float(z)))
            drawn.add(f.triangles_drawn)
            bytes_.append(gpu.tracker.bytes)
            objects.append(gpu.tracker.count)
        levels = pipe.scene.lod.levels(0)
        assert len(drawn) >= 4                      # the zoom went through several levels
        assert len(pipe.scene.lod.items[0].vaos) <= len(levels) - 1
        # at most every level's index buffer and its own vertices once, whatever the zoom did
        item = pipe.scene.items[0].item
        per_vertex = sum(a[0].nbytes for a in (item.positions, item.normals, item.uvs,
                                                item.colors) if a is not None)
        assert max(bytes_) <= before + sum(lv.indices.nbytes + lv.vertices.size * per_vertex
                                           for lv in levels[1:])
        last = steps // 4                           # the last cycle allocates nothing
        assert len(set(bytes_[-last:])) == 1 and len(set(objects[-last:])) == 1
    finally:
        pipe.release()


def test_cli_flag(tmp_path):
    out = tmp_path / "b.png"
    r = subprocess.run([sys.executable, "-m", "pixelview", "render", str(MODELS / "bunny.ply"),
                        "-o", str(out), "--size", "160x90", "--lod", "on", "--lod-error", "1"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert out.exists()
    r = subprocess.run([sys.executable, "-m", "pixelview", "render", str(MODELS / "bunny.ply"),
                        "-o", str(out), "--lod", "sometimes"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert r.stderr.startswith("pixelview: error: ") and "--lod" in r.stderr


def test_instances_share_their_levels_and_index_buffers(gpu, scenes):
    import dataclasses

    from pixelview.scene.model import Scene

    item = scenes["bunny.ply"].items[0]
    twin = dataclasses.replace(item, transform=item.transform @ np.diag([1.0, 1.0, 1.0, 1.0]),
                               object_id=2)
    twin.transform[0, 3] += 0.3
    pipe = Pipeline(gpu)
    try:
        pipe.set_scene(Scene(items=[item, twin]))
        f = pipe.render(_fast(mode="on", error=1.0))
        assert f.triangles_drawn < f.triangles
        lod = pipe.scene.lod
        a, b = lod.items
        assert a.mesh is b.mesh and a.future is b.future
        used = {k for i in lod.items for k in i.vaos}
        assert len(a.mesh.ibos) == len(used)     # one index buffer per level, not per item
    finally:
        pipe.release()
