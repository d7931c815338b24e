"""``pixelview bench gpu`` (``make bench-gpu``; issue 21 item 4): the benchmark to run first
the day a real GPU is lent, in at most 5 minutes, its report in a scratch folder.

Rows: the paper's Table 2 (the bundled scene at 1280 x 720, PixelSize 4, 1 to 100 lights, the
paper path and the fast path) and a sprite bake (the lumberjack's frames at 64 px, frame by
frame and on atlas pages) where the shared test models are present. Each row records two
times per frame, side by side:

- ``wall_ms``: CPU wall clock around ``Pipeline.render`` and ``ctx.finish()`` (what a caller
  waits; it includes the driver's CPU work and, on a software renderer, all of it);
- ``gpu_ms``: a GL timer query (``GL_TIME_ELAPSED``) around the same commands: the time the
  GPU spent on them (on llvmpipe, the rasteriser threads' time as Mesa reports it).

The paper's RTX 2060 numbers (Table 2: 14.88 ms at 1 light, 80.21 ms at 100) are the anchor
rows, printed beside ours. The device, the driver and the GL version come from the context in
use. ``--quick`` (CI, on llvmpipe): 1 and 100 lights, a small frame count and no sprites: a
correctness run of the same code; its times mean nothing.
"""

from __future__ import annotations

import getpass
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from ..chain.pipeline import Pipeline
from ..gpu.context import GPU
from ..params import ChainParams
from ..scene.readers.load import load_scene
from ..sprites.atlas import PAGE_PIXELS
from ..sprites.render import SPRITE_DEFAULTS, render_sheet
from . import cases as C, scenes
from .machine import machine_info
from .scenes import testdata_dir
from .timing import loadavg

DESCRIPTION = __doc__.split("\n\n")[0]
#: the whole run stays under this (rows that would start after it are listed as skipped)
BUDGET_S = 270.0
LIGHTS = (1, 5, 10, 25, 50, 75, 100)
QUICK_LIGHTS = (1, 100)


def add_arguments(p) -> None:
    p.add_argument("--quick", action="store_true",
                   help="1 and 100 lights, few frames, no sprite rows (a correctness run)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="folder for gpu.json and gpu.md (default: a per-user scratch folder)")
    p.add_argument("--frames", type=int, default=None, help="timed frames a row (default 20, "
                   "quick 2)")
    p.add_argument("--budget", type=float, default=BUDGET_S, metavar="S",
                   help=f"seconds the whole run may take (default {BUDGET_S:g})")


def scratch() -> Path:
    return Path(tempfile.gettempdir()) / f"pixelview-bench-gpu-{getpass.getuser()}"


def time_frames(gpu, render, warmup: int, frames: int) -> dict:
    """``render()`` ``warmup`` times, then ``frames`` times with a timer query around the
    commands and ``ctx.finish()`` inside the wall-clock region."""
    res = gpu.resources("bench gpu")
    q = res.query(time=True)
    try:
        for _ in range(warmup):
            render()
            gpu.finish()
        wall, dev = [], []
        for _ in range(frames):
            t0 = time.perf_counter()
            with q:
                render()
            gpu.finish()
            wall.append((time.perf_counter() - t0) * 1e3)
            dev.append(q.elapsed / 1e6)
    finally:
        res.release()
    return {"frames": frames, "wall_ms": round(float(np.median(wall)), 4),
            "gpu_ms": round(float(np.median(dev)), 4),
            "wall_ms_all": [round(x, 4) for x in wall], "gpu_ms_all": [round(x, 4) for x in dev]}


def table2_rows(gpu, lights, frames: int, deadline: float) -> list:
    scene = scenes.default_scene()
    rows = []
    for n in lights:
        for path, f in C.PATHS.items():
            row = {"section": "table2", "path": path, "lights": n, "size": [1280, 720], "P": 4,
                   "paper_gpu_ms": C.PAPER_TABLE2[n][1], "paper_cpu_ms": C.PAPER_TABLE2[n][0]}
            if time.perf_counter() > deadline:
                rows.append({**row, "skipped": "time budget"})
                continue
            p = f(C.base_params((1280, 720), 4, lights=n))
            pipe = Pipeline(gpu)
            try:
                pipe.set_scene(scene)
                row.update(time_frames(gpu, lambda: pipe.render(p), 2, frames))
            finally:
                pipe.release()
            rows.append(row)
    return rows


def sprite_rows(gpu, deadline: float) -> list:
    """The lumberjack's Walk, 8 directions at 64 px (PixelSize 4): frames per second one at a
    time and on atlas pages (wall clock around the whole sheet; no timer query: a sheet is
    many frames and reads back)."""

    data = testdata_dir()
    model = None if data is None else data / "animated" / "lumberjack" / "lumberjack.glb"
    if model is None or not model.is_file():
        return [{"section": "sprites", "skipped": "shared test models not found"}]
    p = ChainParams().apply(SPRITE_DEFAULTS).set("sprites", clips="Walk", fps=12.0,
                                                  directions=8)
    rows = []
    pipe = Pipeline(gpu)
    try:
        pipe.set_scene(load_scene(model))
        render_sheet(pipe, p, "warm-up")
        for label, pages in (("frame by frame", 0), ("atlas pages", PAGE_PIXELS)):
            if time.perf_counter() > deadline:
                rows.append({"section": "sprites", "mode": label, "skipped": "time budget"})
                continue
            t0 = time.perf_counter()
            sheet = render_sheet(pipe, p, "bench", page_pixels=pages)
            gpu.finish()
            dt = time.perf_counter() - t0
            rows.append({"section": "sprites", "mode": label, "frames": len(sheet.frames),
                         "wall_s": round(dt, 3), "frames_per_s": round(len(sheet.frames) / dt, 2)})
    finally:
        pipe.release()
    return rows


def run(args) -> dict:
    t_start = time.perf_counter()
    deadline = t_start + float(args.budget)
    frames = args.frames or (2 if args.quick else 20)
    gpu = GPU.headless()
    try:
        info = machine_info(gpu)
        res = {"command": "pixelview bench gpu" + (" --quick" if args.quick else ""),
               "started_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
               "device": info["gl_renderer"], "driver": f"{info['gl_vendor']}: "
               f"{info['gl_version']}", "machine": info, "load_before": loadavg(),
               "times": {"wall_ms": "CPU wall clock around Pipeline.render and ctx.finish()",
                         "gpu_ms": "GL timer query (GL_TIME_ELAPSED) around the same "
                                   "commands"},
               "anchor": "Hou et al. 2023, Table 2, RTX 2060: 14.88 ms at 1 light, "
                         "80.21 ms at 100 (GPU)"}
        with gpu.activate():
            res["rows"] = table2_rows(gpu, QUICK_LIGHTS if args.quick else LIGHTS, frames,
                                      deadline)
            if not args.quick:
                res["rows"] += sprite_rows(gpu, deadline)
        res["load_after"] = loadavg()
        res["seconds"] = round(time.perf_counter() - t_start, 2)
    finally:
        gpu.release()
    out = Path(args.out) if args.out else scratch()
    out.mkdir(parents=True, exist_ok=True)
    (out / "gpu.json").write_text(json.dumps(res, indent=1) + "\n")
    (out / "gpu.md").write_text(report(res))
    res["out"] = str(out)
    return res


def report(res: dict) -> str:
    lines = [f"# pixelview bench gpu: {res['device']}", "",
             f"- command: `{res['command']}`, {res['started_utc']} UTC, {res['seconds']} s, "
             f"load {res['load_before']:.2f} -> {res['load_after']:.2f}",
             f"- device: {res['device']}; driver: {res['driver']}",
             f"- wall_ms: {res['times']['wall_ms']}; gpu_ms: {res['times']['gpu_ms']}",
             f"- anchor: {res['anchor']}", "",
             "| path | lights | wall ms | GPU ms (timer query) | paper GPU ms (RTX 2060) | "
             "ours / paper (GPU) |", "|---|---|---|---|---|---|"]
    for r in res["rows"]:
        if r["section"] != "table2":
            continue
        if "skipped" in r:
            lines.append(f"| {r['path']} | {r['lights']} | skipped ({r['skipped']}) | | "
                         f"{r['paper_gpu_ms']} | |")
            continue
        lines.append(f"| {r['path']} | {r['lights']} | {r['wall_ms']:.2f} | {r['gpu_ms']:.2f} "
                     f"| {r['paper_gpu_ms']} | {r['gpu_ms'] / r['paper_gpu_ms']:.2f}x |")
    sprites = [r for r in res["rows"] if r["section"] == "sprites"]
    if sprites:
        lines += ["", "| sprite bake (lumberjack Walk, 8 directions, 64 px) | frames | s | "
                  "frames/s |", "|---|---|---|---|"]
        for r in sprites:
            if "skipped" in r:
                lines.append(f"| {r.get('mode', '')} | skipped ({r['skipped']}) | | |")
            else:
                lines.append(f"| {r['mode']} | {r['frames']} | {r['wall_s']} | "
                             f"{r['frames_per_s']} |")
    return "\n".join(lines) + "\n"


def command(args) -> int:
    res = run(args)
    print(f"wrote {res['out']}/gpu.md and gpu.json ({res['seconds']} s on {res['device']})")
    return 0
