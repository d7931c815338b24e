"""Issue 13, item 4: a prototype of "full-resolution edges only where the block image has an
edge", timed against the paper and the fast path (docs/performance.md, "A point between the two
paths"; the measured rows are in docs/benchmarks.md).

One prototype frame: the fast path's frame (block G-buffer, lighting and Canny: the block
colours); seeds S = its outline blocks | blocks whose block-grid gradient magnitude > T; the
full-resolution G-buffer, lighting and Canny (blur, Sobel, NMS on the spans of 16-pixel tile rows
of M = S dilated by 2 blocks, passes.coverage.Region; exact hysteresis) with their outline blocks
kept inside S dilated by 1 block (there the NMS saw only computed pixels, so those outline blocks
are the paper path's own). Quality: outline blocks within one block of the paper path's
(precision / recall, the benchmark's measure). Time: the three chains alternating in batches,
each keeping its best median.

    PYTHONPATH=$PWD flock -x $LOCK python scripts/between_paths.py [T] [MODEL]
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy import ndimage

from pixelview.bench import cases as C, scenes
from pixelview.bench.lod_rows import outline_near
from pixelview.gpu.context import GPU, read_texture
from pixelview.passes.base import TILE
from pixelview.passes.coverage import Region
from pixelview.passes.edges import EdgeDetector
from pixelview.passes.lighting import GBufferPass, LightingPass, background_gray
from pixelview.chain.pipeline import Pipeline
from pixelview.chain.request import RenderRequest
from pixelview.chain.steps import EdgeStep, GBufferStep, LightingStep

W, H, P = 1280, 720, 4


def dilate(a: np.ndarray, r: int) -> np.ndarray:
    return ndimage.binary_dilation(a, np.ones((2 * r + 1, 2 * r + 1), bool))


def main(T: float, model: str | None) -> None:
    gpu = GPU.headless()
    with gpu.activate():
        pipe = Pipeline(gpu)
        scene = scenes.default_scene() if model is None else scenes.model_scenes((model,))[0][1]
        pipe.set_scene(scene)
        paper = C.base_params((W, H), P)
        fast = C.fast_path(paper)
        gb, lit, edges = GBufferPass(gpu), LightingPass(gpu), EdgeDetector(gpu)
        own = {GBufferStep: gb, LightingStep: lit, EdgeStep: edges}
        request = RenderRequest(skip_unused=False)
        rows = -(-H // TILE)
        spans = gpu.ctx.texture((1, rows), 2, dtype="f4")
        bg = background_gray(paper.output.background)

        def between(parts=None) -> np.ndarray:
            t0 = time.perf_counter()
            f = pipe.render(fast)
            seeds = (f.read("outline") > 0.5) | (f.read("magnitude") > T)
            m, keep = dilate(seeds, 2), dilate(seeds, 1)
            sp = np.zeros((rows, 2), np.float32)
            k = TILE // P
            for j in range(rows):
                xs = np.flatnonzero(m[j * k:(j + 1) * k].any(axis=0))
                if xs.size:
                    sp[j] = (xs[0] * P // TILE, -(-(xs[-1] + 1) * P // TILE))
            spans.write(sp.tobytes())
            t1 = time.perf_counter()
            # the paper path's G-buffer, lighting and edge steps on passes of their own, the
            # edges on the spans only (the lighting shades every covered pixel)
            ctx = pipe.scene_context(paper, request)
            for step in ctx.plan.steps[:2]:
                own[type(step)].run(step, ctx)
            ctx.region = Region(spans, (W, H), bg)
            own[EdgeStep].run(ctx.plan.step(EdgeStep), ctx)
            out = (read_texture(ctx.get("outline_scattered")) > 0.5) & keep
            if parts is not None:
                parts.append(((t1 - t0) * 1e3, (time.perf_counter() - t1) * 1e3))
            return out

        ref = pipe.render(paper).read("outline") > 0.5
        got_fast = pipe.render(fast).read("outline") > 0.5
        got = between()
        share = float(dilate((pipe.render(fast).read("outline") > 0.5), 2).mean())
        print(f"T {T}: outline P/R within one block vs the paper path: fast "
              f"{outline_near(got_fast, ref)}, between {outline_near(got, ref)}")

        def batch(fn, n: int = 8) -> float:
            ts = []
            for _ in range(n):
                t = time.perf_counter()
                fn()
                gpu.finish()
                ts.append((time.perf_counter() - t) * 1e3)
            return float(np.median(ts))

        fns = {"paper": lambda: pipe.render(paper), "fast": lambda: pipe.render(fast),
               "between": between}
        best = {k: float("inf") for k in fns}
        for _ in range(4):
            for k, fn in fns.items():
                best[k] = min(best[k], batch(fn))
        parts: list = []
        for _ in range(6):
            between(parts)
        print({k: round(v, 2) for k, v in best.items()},
              f"between / fast {best['between'] / best['fast']:.2f}x, paper / fast "
              f"{best['paper'] / best['fast']:.2f}x; between's parts (fast frame + seeds, "
              f"full-resolution G-buffer + lighting + Canny) ms "
              f"{np.median(np.array(parts), axis=0).round(2)}; seed-only mask share {share:.3f}")
        for p in (gb, lit, lit.coverage, edges):
            p.release()
        spans.release()
        pipe.release()
    gpu.release()


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 40.0,
         sys.argv[2] if len(sys.argv) > 2 else None)
