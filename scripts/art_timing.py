"""Issue 20's frame-time goal (docs/benchmarks.md, "Pixel art (issue 20)"): a style's sprite
sheet against the same sheet with the ``art`` stages at their defaults (the same lighting,
outlines, dither and palette; no line stage, no fills), the two alternately, best of
``--reps`` each, no buffers read back. Two sheets a model:

- short: the first clip, 2 frames a direction, 8 directions (16 frames; the bench's sheet);
- full (``--full``): every clip at 12 fps, 8 directions, as a user bakes it.

Prints, per model and sheet, the wall-clock ratio and ms per frame, and the ratio of the
process's CPU time (all of llvmpipe's threads; less sensitive to other processes than the wall
clock, not a substitute for it).

    python scripts/art_timing.py [--full] [--style clean] [--reps 3] [MODEL_SUBSTRING ...]

Default models: lumberjack greenman AnimatedMorphCube. Under a minute on a quiet 2-core VM.
"""

from __future__ import annotations

import sys
import time

from pixelview.bench.art import animated_models, sheet_params, timing_params
from pixelview.bench.scenes import testdata_dir
from pixelview.bench.timing import loadavg

MODELS = ("lumberjack", "greenman", "AnimatedMorphCube")


def paired(pipe, p, base, reps: int) -> dict:
    """Best wall and CPU seconds of each sheet, alternately (other processes only add)."""
    from pixelview.sprites.render import render_sheet

    for q in (base, p):                                  # warm-up: programs, targets
        render_sheet(pipe, q, "bench", want_buffers=False)
    best = {k: float("inf") for k in ("pw", "bw", "pc", "bc")}
    n = 1
    for _ in range(reps):
        for k, q in (("b", base), ("p", p)):
            w, c = time.perf_counter(), time.process_time()
            sheet = render_sheet(pipe, q, "bench", want_buffers=False)
            best[k + "w"] = min(best[k + "w"], time.perf_counter() - w)
            best[k + "c"] = min(best[k + "c"], time.process_time() - c)
            n = len(sheet.frames)
    return {"frames": n, "ms": 1000.0 * best["pw"] / n, "base_ms": 1000.0 * best["bw"] / n,
            "ratio": best["pw"] / best["bw"], "cpu_ratio": best["pc"] / best["bc"]}


def main(argv) -> int:
    from pixelview.chain.pipeline import Pipeline
    from pixelview.gpu.context import GPU
    from pixelview.scene.readers.load import load_scene

    full = "--full" in argv
    style, reps, words = "clean", 3, []
    it = iter(argv)
    for a in it:
        if a == "--style":
            style = next(it)
        elif a == "--reps":
            reps = int(next(it))
        elif not a.startswith("--"):
            words.append(a)
    models = [m for m in animated_models(testdata_dir())
              if any(s in str(m) for s in (words or MODELS))]
    gpu = GPU.headless()
    pipe = Pipeline(gpu)
    print(f"style {style}, best of {reps}, load {loadavg()}", flush=True)
    try:
        for m in models:
            pipe.set_scene(load_scene(m))
            p, base = sheet_params(style), sheet_params(style, art_off=True)
            sheets = [("short", timing_params(p), timing_params(base))]
            if full:
                sheets.append(("full", p, base))
            for name, q, b in sheets:
                r = paired(pipe, q, b, reps)
                print(f"{m.parent.name:28s} {name:5s} {r['frames']:4d} frames  ratio "
                      f"{r['ratio']:.2f}  ({r['ms']:.2f} / {r['base_ms']:.2f} ms a frame)  "
                      f"cpu ratio {r['cpu_ratio']:.2f}", flush=True)
    finally:
        pipe.release()
        gpu.release()
    print(f"load {loadavg()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
