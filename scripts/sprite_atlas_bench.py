"""Sprite baking frame by frame against atlas pages (issue 21 goal 1; docs/benchmarks.md,
"Sprite baking on atlas pages"), in one run: for each shared animated model, the same sheet
rendered with ``page_pixels=0`` (today's loop) and on pages (the default), frames per second
of each (wall clock around ``render_sheet``), the two sheets compared byte for byte; then, on
one model, the per-frame cost split of each way (phases ended by ``ctx.finish()``, which
serialises the work: the split's sum exceeds the unsplit time).

    .venv/bin/python scripts/sprite_atlas_bench.py [--directions 4] [--fps 4] [--models a b]
                                                   [--json out.json]

Run it under the CPU lock, exclusively (docs/benchmarks.md says how).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pixelview.sprites.atlas import PAGE_PIXELS, render_cells  # noqa: E402
from pixelview.bench.scenes import testdata_dir  # noqa: E402
from pixelview.sprites.export.formats import write_formats  # noqa: E402
from pixelview.gpu.context import GPU  # noqa: E402
from pixelview.params import ChainParams  # noqa: E402
from pixelview.chain.pipeline import Pipeline  # noqa: E402
from pixelview.chain.request import RenderRequest  # noqa: E402
from pixelview.scene.readers.load import load_scene  # noqa: E402
from pixelview.sprites import render as sprites  # noqa: E402


def models(names):
    root = testdata_dir() / "animated"
    found = sorted(p for p in root.glob("*/*.gl*") if "joints_weights" not in p.name)
    return [p for p in found if not names or p.stem in names]


def sheet_params(directions: int, fps: float, style: str) -> ChainParams:
    """The command's sheet: its defaults, ``style`` (the command's default 'clean', or
    'paper': the chain's defaults), all clips at ``fps``, 64 px."""
    from pixelview.styles import apply_style

    return apply_style(style).apply(sprites.SPRITE_DEFAULTS).set(
        "sprites", directions=directions, clips="all", fps=fps, sprite_size=64)


def timed_sheet(pipe, p, pages):
    t = time.perf_counter()
    s = sprites.render_sheet(pipe, p, "bench", page_pixels=pages)
    return s, time.perf_counter() - t


def split_alone(pipe, p, n: int) -> dict:
    """Per-frame phases of today's loop over the first ``n`` frames of the sheet: the pose,
    each pass (``RenderRequest(timing=True)``), the read back."""
    setup = sprites._SheetSetup(pipe, p)
    acc: dict = {}
    with setup as sp:
        cells, _ = sprites.views(sp)
        jobs = sprites._frame_jobs(pipe, sp, cells, setup.clips, setup.animated, False)[:n]
        req = setup.request.replace(timing=True)
        for job in jobs:
            t = time.perf_counter()
            if job.pose is not None:
                job.pose()
            acc["pose"] = acc.get("pose", 0.0) + time.perf_counter() - t
            f = pipe.render(job.params, req)
            for k, v in f.timings.items():
                acc[k] = acc.get(k, 0.0) + v / 1e3
            t = time.perf_counter()
            f.read("final_blocks")
            acc["readback"] = acc.get("readback", 0.0) + time.perf_counter() - t
    return {k: round(1e3 * v / len(jobs), 3) for k, v in acc.items()}


def split_pages(pipe, p) -> dict:
    setup = sprites._SheetSetup(pipe, p)
    stats: dict = {}
    with setup as sp:
        cells, _ = sprites.views(sp)
        jobs = sprites._frame_jobs(pipe, sp, cells, setup.clips, setup.animated, False)
        render_cells(pipe, jobs, setup.request, page_pixels=PAGE_PIXELS, stats=stats)
    return {k: round(1e3 * v / len(jobs), 3) for k, v in stats.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--directions", type=int, default=4)
    ap.add_argument("--fps", type=float, default=4.0)
    ap.add_argument("--models", nargs="*", default=[])
    ap.add_argument("--split-model", default="lumberjack")
    ap.add_argument("--style", default="clean")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    gpu = GPU.headless()
    pipe = Pipeline(gpu)
    p = sheet_params(a.directions, a.fps, a.style)
    out = {"started_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
           "load_before": os.getloadavg(), "device": gpu.info()["renderer"],
           "directions": a.directions, "fps": a.fps, "style": a.style, "sprite_size": 64,
           "pixel_size": 4, "page_pixels": PAGE_PIXELS, "rows": []}
    total = [0, 0.0, 0.0]
    for m in models(a.models):
        pipe.set_scene(load_scene(m))
        sprites.render_sheet(pipe, p.set("sprites", directions=1), "warm-up")
        before, tb = timed_sheet(pipe, p, 0)
        after, ta = timed_sheet(pipe, p, PAGE_PIXELS)
        n = len(before.frames)
        same = all(np.array_equal(before.layers[k], after.layers[k]) for k in before.layers)
        row = {"model": m.name, "frames": n, "alone_s": round(tb, 3), "pages_s": round(ta, 3),
               "alone_fps": round(n / tb, 2), "pages_fps": round(n / ta, 2),
               "speedup": round(tb / ta, 3), "identical": bool(same)}
        total[0] += n
        total[1] += tb
        total[2] += ta
        print(json.dumps(row), flush=True)
        out["rows"].append(row)
        if m.stem == a.split_model:
            out["split_alone_ms_per_frame"] = split_alone(pipe, p, 24)
            out["split_pages_ms_per_frame"] = split_pages(pipe, p)
            with tempfile.TemporaryDirectory() as tmp:
                t = time.perf_counter()
                write_formats(after, Path(tmp) / "s.png", p, ["png"])
                out["encoding_png_ms_per_frame"] = round(1e3 * (time.perf_counter() - t) / n,
                                                         3)
            print(json.dumps({k: out[k] for k in out if k.startswith(("split", "encoding"))}),
                  flush=True)
    out["total"] = {"frames": total[0], "alone_fps": round(total[0] / total[1], 2),
                    "pages_fps": round(total[0] / total[2], 2),
                    "speedup": round(total[1] / total[2], 3)}
    out["load_after"] = os.getloadavg()
    out["finished_utc"] = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())
    print(json.dumps(out["total"]))
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1) + "\n")
    pipe.release()
    gpu.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
