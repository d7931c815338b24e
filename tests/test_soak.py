"""Soak (issue "Hard cases", 5): 10,000 frames of the chain with random parameter changes and
100 model loads from the real corpus, broken files among them. GPU bytes (counted textures and
buffers) and RSS stay within 5 %.

Method: a frame's GPU memory follows its parameters (the chain frees what a frame does not use),
so every sample is one frame of the same base parameters and model after the random ones;
samples start after a warm-up that has loaded every model once; RSS is read after
``malloc_trim`` (see ``trim_heap``). Small frames keep it fast (this is about leaks, not
speed)."""

from __future__ import annotations

import gc
import time
from pathlib import Path

import numpy as np
import pytest

from pixelview.errors import LoadError
from pixelview.params import ChainParams
from pixelview.scene.readers.load import load_scene
from pixelview.viewer.core import rss_bytes

from loader_util import MODELS  # noqa: E402

FRAMES = 10_000
LOADS = 100
WARMUP = 2_500     # every model of the list has been loaded once by then
GOOD = ["BoxTextured-glTF/BoxTextured.gltf", "CesiumMilkTruck.glb", "fuze/fuze.obj",
        "tinyobjloader/cornell_box.obj", "featuretype.STL", "bunny.ply", "spot.obj",
        "SimpleSparseAccessor/SimpleSparseAccessor.gltf", "Box_Draco.glb",
        "one_face_mirror/one_face_123_mirror.gltf", "box_UTF16BE.obj", "mat_test/mat_test.obj"]
BAD = ["validator/empty_file.glb", "validator/invalid_magic.glb", "MissingBin/BoxTextured.gltf",
       "gltf1/box-textured-binary.glb", "BoxMeshopt.glb", "BoxWithInfinites.glb"]


def trim_heap() -> None:
    """Hand freed heap back to the OS before reading RSS (glibc keeps the arenas of large
    temporary arrays, e.g. a decoded 2048^2 texture, so RSS would measure the allocator's
    cache, swinging by tens of MiB between samples, not what is in use)."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def random_change(rng, p: ChainParams) -> ChainParams:
    k = rng.integers(0, 12)
    if k == 0:
        return p.set("lighting", lights=int(rng.integers(1, 17)), beta=float(rng.uniform(0, 256)))
    if k == 1:
        return p.set("pixelate", pixel_size=int(rng.integers(1, 13)),
                     mode=str(rng.choice(["center", "average", "edge_aware"])))
    if k == 2:
        return p.set("dither", mode=str(rng.choice(["bayer", "paper", "none"])),
                     levels=int(rng.integers(2, 9)), dither_size=int(rng.integers(1, 4)))
    if k == 3:
        return p.set("dither", palette=str(rng.choice(["", "pico8", "gameboy", "nes"])))
    if k == 4:
        return p.set("edge", source=str(rng.choice(["image", "geometry", "both", "none"])))
    if k == 5:
        return p.set("edge", hysteresis_passes=int(rng.choice([0, 0, 4, 16])),
                     blur_size=int(rng.choice([1, 3, 5])), canny_8bit=bool(rng.integers(0, 2)))
    if k == 6:
        return p.set("lighting", resolution=str(rng.choice(["full", "block"])))
    if k == 7:
        return p.set("edge", resolution=str(rng.choice(["full", "block"])))
    if k == 8:
        return p.set("output", size=(int(rng.integers(16, 97)), int(rng.integers(16, 73))))
    if k == 9:
        return p.set("camera", yaw=float(rng.uniform(-180, 180)),
                     pitch=float(rng.uniform(-80, 80)),
                     projection=str(rng.choice(["perspective", "orthographic"])))
    if k == 10:
        return p.set("pixelate", outline=bool(rng.integers(0, 2)),
                     outline_width=int(rng.integers(1, 4)))
    return p.set("output", transparent=bool(rng.integers(0, 2)))


@pytest.mark.slow
def test_soak_10000_frames_100_loads(pipeline):
    rng = np.random.default_rng(2023)
    base = ChainParams().set("output", size=(64, 48))
    params = base
    load_at = set(np.linspace(50, FRAMES - 50, LOADS).astype(int))
    order = [MODELS / (GOOD + BAD)[i % (len(GOOD) + len(BAD))] for i in range(LOADS)]
    pipeline.set_scene(load_scene(MODELS / GOOD[0]))
    loads = failures = 0
    samples = []
    scene_bytes: dict = {}     # model -> bytes of its upload: the same at every reload
    t0 = time.perf_counter()
    for n in range(1, FRAMES + 1):
        params = random_change(rng, params)
        if n in load_at:
            path = order[loads + failures]
            try:
                pipeline.set_scene(load_scene(path))
                loads += 1
                up = pipeline.gpu.tracker.by_owner().get("scene", 0)
                assert scene_bytes.setdefault(path.name, up) == up, (path.name, up)
            except LoadError as e:
                failures += 1
                assert str(e).startswith(path.name)
        f = pipeline.render(params)
        if n % 250 == 0:
            a = f.read("final")
            assert np.isfinite(a).all() and a.min() >= 0.0 and a.max() <= 1.0
        if n % 500 == 0 and n >= WARMUP:
            # like with like: the same model and parameters at every sample
            pipeline.set_scene(load_scene(MODELS / GOOD[0]))
            pipeline.render(base)
            gc.collect()
            trim_heap()
            owners = pipeline.gpu.tracker.by_owner()
            chain = sum(b for o, b in owners.items() if o != "scene")
            samples.append((n, chain, pipeline.gpu.tracker.count, rss_bytes()))
    seconds = time.perf_counter() - t0
    assert loads + failures == LOADS and failures > 0 and loads > failures
    table = "\n".join(f"frame {n}: chain gpu {g} B ({c} objects), rss {r / 2 ** 20:.1f} MiB"
                      for n, g, c, r in samples)
    print(f"{FRAMES} frames, {loads} loads and {failures} refused files in {seconds:.0f} s\n"
          f"{table}")
    # the chain's own GPU bytes (the scene upload is checked per model above)
    assert len(scene_bytes) >= 5
    g0 = samples[0][1]
    assert all(abs(g - g0) <= 0.05 * g0 for _, g, _, _ in samples), table
    r0 = samples[0][3]
    assert max(r for *_, r in samples) <= 1.05 * r0, table


def test_headless_pipeline_releases_pipeline_then_context_also_on_error():
    """``headless_pipeline`` owns its context: everything it made is gone on leaving the block,
    an exception included (the exception itself goes through)."""
    from pixelview.chain.pipeline import headless_pipeline
    from scenes import primitive_scene

    cube_scene = primitive_scene()
    with headless_pipeline(cube_scene) as pipe:
        f = pipe.render(ChainParams().set("output", size=(64, 48)))
        assert len(np.unique(f.final_rgba8()[..., :3].reshape(-1, 3), axis=0)) > 4  # drawn
        gpu = pipe.gpu
        assert gpu.tracker.bytes > 0
    assert pipe.scene is None and gpu.tracker.bytes == 0 and gpu._released
    with pytest.raises(RuntimeError, match="inside"):
        with headless_pipeline(cube_scene) as pipe:
            gpu = pipe.gpu
            raise RuntimeError("inside")
    assert pipe.scene is None and gpu.tracker.bytes == 0 and gpu._released
