"""The viewer's frame rate on a dense model with and without levels of detail (issue 13;
docs/performance.md, "Level of detail"): the window's ``ViewerCore`` drawing into an offscreen
framebuffer of the window's size (as ``pixelview/bench/viewer.py``: chain, panel, statistics
overlay, our ImGui renderer; only the window system's swap is left out), fast path
(``lighting.resolution = block``), ``lod.mode`` auto against off in alternating batches of
``FRAMES`` frames after ``WARMUP``, each mode keeping its best batch (lowest median wall time).
The levels are waited for before the first auto batch, so every timed frame draws a level.

    PYTHONPATH=$PWD flock -x $LOCK python scripts/viewer_lod_fps.py [MODEL] [BATCHES]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pixelview.bench.scenes import testdata_dir
from pixelview.gpu.context import GPU
from pixelview.chain.pipeline import Pipeline
from pixelview.scene.readers.load import load_scene
from pixelview.viewer.core import ViewerCore, ViewerOptions

WINDOW = (1280, 720)
WARMUP, FRAMES = 3, 15


def batch(gpu, core, target) -> dict:
    for _ in range(WARMUP):
        core.render(target, 1 / 60)
        gpu.finish()
    wall, cpu = [], []
    for _ in range(FRAMES):
        t, c = time.perf_counter(), time.process_time()
        core.render(target, 1 / 60)
        gpu.finish()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return {"wall_ms": 1e3 * float(np.median(wall)), "cpu_ms": 1e3 * float(np.median(cpu)),
            "triangles": core.pipeline.scene.last_triangles}


def main(argv) -> None:
    model = Path(argv[1]) if len(argv) > 1 and argv[1] else testdata_dir() / "igea.ply"
    batches = int(argv[2]) if len(argv) > 2 else 3
    gpu = GPU.headless()
    res = gpu.resources("viewer lod fps window")
    target = res.framebuffer([res.texture(WINDOW, 4)])
    pipe = Pipeline(gpu)
    core = ViewerCore(gpu, pipe, load_scene, ViewerOptions(window_size=WINDOW, model=str(model)))
    try:
        core.loader.wait()
        core.render(target, 1 / 60)                 # the model uploaded
        core.apply(params=core.params.set("lighting", resolution="block"), message=None)
        best: dict = {}
        for _ in range(batches):
            for mode in ("auto", "off"):
                core.apply(params=core.params.set("lod", mode=mode))
                if mode == "auto":
                    core.render(target, 1 / 60)     # asks for the levels
                    pipe.scene.levels().wait()
                r = batch(gpu, core, target)
                print(f"lod {mode}: {1e3 / r['wall_ms']:.1f} FPS, {r['wall_ms']:.1f} ms wall, "
                      f"{r['cpu_ms']:.1f} ms CPU, {r['triangles']:,} triangles", flush=True)
                if mode not in best or r["wall_ms"] < best[mode]["wall_ms"]:
                    best[mode] = r
        size = core.frame.size if core.frame else None
        print(f"{model.name}, window {WINDOW[0]}x{WINDOW[1]}, render size {size}, panel "
              f"{core.show_panel}, overlay {core.show_overlay}; best of {batches} batches "
              f"of {FRAMES}:")
        for mode, r in best.items():
            print(f"  lod {mode}: {1e3 / r['wall_ms']:.1f} FPS ({r['wall_ms']:.1f} ms wall, "
                  f"{r['cpu_ms']:.1f} ms CPU, {r['triangles']:,} triangles drawn)")
    finally:
        core.release()
        pipe.release()
        res.release()
        gpu.release()


if __name__ == "__main__":
    main(sys.argv)
