"""Where a dense model's fast-path frame goes, pass by pass, against the 1k-triangle sphere
(issue 13's yardstick; docs/performance.md, "What a triangle costs on llvmpipe"): both
pipelines rendered in turn, frame by frame, with per-pass times (``RenderRequest(timing=True)``:
CPU wall time around ``ctx.finish()`` after each pass), medians over the rounds after a warm-up.

    PYTHONPATH=$PWD flock -x $LOCK python scripts/lod_pass_split.py [MODEL] [ERROR]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from pixelview.bench import cases as C
from pixelview.bench import scenes
from pixelview.gpu.context import GPU
from pixelview.chain.pipeline import Pipeline
from pixelview.chain.request import RenderRequest

ROUNDS, WARMUP = 40, 5


def main(model: str = "igea.ply", error: float = 0.5) -> None:
    gpu = GPU.headless()
    try:
        with gpu.activate():
            runs = {"sphere": scenes.sphere_scene(1010),
                    model: scenes.model_scenes((model,))[0][1]}
            params = C.fast_path(C.base_params((1280, 720), 4)).set("lod", mode="on",
                                                                    error=error)
            pipes = {}
            for name, scene in runs.items():
                pipes[name] = Pipeline(gpu)
                pipes[name].set_scene(scene)
                pipes[name].render(params)          # waits for the levels
            passes = {name: {} for name in runs}
            walls = {name: [] for name in runs}
            drawn = {}
            for r in range(ROUNDS):
                for name, pipe in pipes.items():
                    t0 = time.perf_counter()
                    f = pipe.render(params, RenderRequest(timing=True))
                    gpu.finish()
                    drawn[name] = f.triangles_drawn
                    if r >= WARMUP:
                        walls[name].append((time.perf_counter() - t0) * 1e3)
                        for k, v in f.timings.items():
                            passes[name].setdefault(k, []).append(v)
            a, b = runs
            print(f"| pass | {a} ({drawn[a]:,} triangles) ms | {b} ({drawn[b]:,}) ms | diff |")
            print("|---|---|---|---|")
            for k in dict.fromkeys(list(passes[a]) + list(passes[b])):
                x, y = (float(np.median(passes[n].get(k, [0.0]))) for n in (a, b))
                print(f"| {k} | {x:.2f} | {y:.2f} | {y - x:+.2f} |")
            x, y = (float(np.median(walls[n])) for n in (a, b))
            print(f"| frame (wall) | {x:.2f} | {y:.2f} | {y - x:+.2f} ({y / x:.2f}x) |")
            for p in pipes.values():
                p.release()
    finally:
        gpu.release()


if __name__ == "__main__":
    main(*(sys.argv[1:2] or ["igea.ply"]), *(float(v) for v in sys.argv[2:3]))
