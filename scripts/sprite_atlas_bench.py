"""Sprite baking frame by frame against atlas pages (issue 21 goal 1; docs/benchmarks.md,
"Sprite baking on atlas pages"), in one run: for each shared animated model, the same sheet
rendered with ``page_pixels=0`` (today's loop) and on pages (the default), frames per second
of each (wall clock around ``render_sheet``), the two sheets compared byte for byte; then, on
one model, the per-frame cost split of each way (phases ended by ``ctx.finish()``, which
serialises the work: the split's sum exceeds the unsplit time).

    .venv/bin/python scripts/sprite_atlas_bench.py [--directions 4] [--fps 4] [--models a b]
                          [--styles paper clean] [--no-issue-sheet] [--json out.json]

Then the issue's own sheet (the lumberjack, 8 directions, every clip at 12 fps: 704 frames)
both ways, per style. The frame-by-frame sheet (``page_pixels=0``) is the loop as it was
before atlas batching: in the sheet's order, one render each.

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


def style_rows(pipe, models_, p, out_rows: list, split_model: str, out: dict,
               style: str) -> list:
    """Per model: the sheet frame by frame (before) and on pages (now), frames/s, identical."""
    total = [0, 0.0, 0.0]
    for m in models_:
        pipe.set_scene(load_scene(m))
        sprites.render_sheet(pipe, p.set("sprites", directions=1), "warm-up")
        before, tb = timed_sheet(pipe, p, 0)
        after, ta = timed_sheet(pipe, p, PAGE_PIXELS)
        n = len(before.frames)
        same = all(np.array_equal(before.layers[k], after.layers[k]) for k in before.layers)
        row = {"style": style, "model": m.name, "frames": n, "alone_s": round(tb, 3),
               "pages_s": round(ta, 3), "alone_fps": round(n / tb, 2),
               "pages_fps": round(n / ta, 2), "speedup": round(tb / ta, 3),
               "identical": bool(same)}
        total[0] += n
        total[1] += tb
        total[2] += ta
        print(json.dumps(row), flush=True)
        out_rows.append(row)
        if m.stem == split_model:
            split = {"alone_ms_per_frame": split_alone(pipe, p, 24),
                     "pages_ms_per_frame": split_pages(pipe, p)}
            with tempfile.TemporaryDirectory() as tmp:
                t = time.perf_counter()
                write_formats(after, Path(tmp) / "s.png", p, ["png"])
                split["encoding_png_ms_per_frame"] = round(
                    1e3 * (time.perf_counter() - t) / n, 3)
            out.setdefault("split", {})[style] = split
            print(json.dumps({style: split}), flush=True)
    return total


def issue_sheet(pipe, style: str, reps: int = 1) -> dict:
    """The issue's own sheet: the lumberjack, every clip, 8 directions at 12 fps, 64 px
    (704 frames; the issue's 'today': 65 frames/s), frame by frame and on pages."""
    m = [p for p in models(["lumberjack"])]
    if not m:
        return {}
    pipe.set_scene(load_scene(m[0]))
    p = sheet_params(8, 12.0, style)
    sprites.render_sheet(pipe, p.set("sprites", directions=1), "warm-up")
    row = {"style": style, "model": m[0].name}
    for _ in range(reps):
        before, tb = timed_sheet(pipe, p, 0)
        after, ta = timed_sheet(pipe, p, PAGE_PIXELS)
        n = len(before.frames)
        row.update(frames=n, alone_fps=max(row.get("alone_fps", 0), round(n / tb, 2)),
                   pages_fps=max(row.get("pages_fps", 0), round(n / ta, 2)),
                   identical=all(np.array_equal(before.layers[k], after.layers[k])
                                 for k in before.layers))
    row["speedup"] = round(row["pages_fps"] / row["alone_fps"], 3)
    print(json.dumps({"issue_sheet": row}), flush=True)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--directions", type=int, default=4)
    ap.add_argument("--fps", type=float, default=4.0)
    ap.add_argument("--models", nargs="*", default=[])
    ap.add_argument("--split-model", default="lumberjack")
    ap.add_argument("--styles", nargs="+", default=["paper", "clean"])
    ap.add_argument("--no-issue-sheet", action="store_true",
                    help="skip the issue's 704-frame lumberjack sheet")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    gpu = GPU.headless()
    pipe = Pipeline(gpu)
    out = {"started_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
           "load_before": os.getloadavg(), "device": gpu.info()["renderer"],
           "directions": a.directions, "fps": a.fps, "styles": a.styles, "sprite_size": 64,
           "pixel_size": 4, "page_pixels": PAGE_PIXELS, "rows": [], "total": {},
           "issue_sheet": {}}
    for style in a.styles:
        p = sheet_params(a.directions, a.fps, style)
        n, tb, ta = style_rows(pipe, models(a.models), p, out["rows"], a.split_model, out,
                               style)
        out["total"][style] = {"frames": n, "alone_fps": round(n / tb, 2),
                               "pages_fps": round(n / ta, 2), "speedup": round(tb / ta, 3)}
        print(json.dumps({style: out["total"][style]}), flush=True)
    if not a.no_issue_sheet:
        for style in a.styles:
            out["issue_sheet"][style] = issue_sheet(pipe, style)
    out["load_after"] = os.getloadavg()
    out["finished_utc"] = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())
    print(json.dumps({k: out[k] for k in ("total", "issue_sheet", "load_before",
                                          "load_after", "started_utc", "finished_utc")}))
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1) + "\n")
    pipe.release()
    gpu.release()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
