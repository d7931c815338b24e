"""The sprite section of ``pixelview bench`` (issue 11): the time per sprite frame at 64 x 64
and a folder batch's models per minute at 1 and 2 jobs.

- Frame time: a sheet of the bundled scene, 8 directions at ``sprite_size`` 64 (PixelSize 2:
  a 128 x 128 render per frame, the whole chain, the block image read back), timed around
  ``render_sheet`` after one warm-up sheet; then the files (png + aseprite + gif) timed apart.
- Batch: ``pixelview sprites FOLDER`` as a real process over shared test models (those present;
  four animated, so a model is a real sheet of 128 frames (8 directions x 2 pitches x 8), each
  model twice: a batch of 16, so the batch's fixed start (about 4 s: the imports, trimesh's most
  of them, the context and the shader programs) is not most of it), ``--jobs 1`` and ``--jobs 2`` alternating, each batch's load average before and after
  recorded; the best of each kept (other processes only ever add time). On a machine shared
  with other work the ratio is what it measured, not what two idle cores give.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..chain.pipeline import Pipeline
from ..params import ChainParams
from ..sprites.export.formats import write_formats
from ..sprites.render import SPRITE_DEFAULTS, render_sheet
from .scenes import testdata_dir
from .timing import loadavg

BATCH_MODELS = ("CesiumMilkTruck.glb", "animated/lumberjack/lumberjack.glb",
                "animated/greenman/greenman.glb",
                "animated/luanti_spider/gltf_spider_animated.gltf", "bunny.ply", "spot.obj",
                "igea.ply", "Spider_ascii.stl")
BATCH_ARGS = ("--directions", "8", "--pitches", "20,45", "--size", "64", "--pixel-size", "2",
              "--palette", "pico8", "--frames", "8", "--format", "png", "aseprite")


def frame_time(b, directions: int = 8, size: int = 64, reps: int = 3) -> dict:

    p = (ChainParams().apply(SPRITE_DEFAULTS).set("pixelate", pixel_size=2)
         .set("dither", palette="pico8")
         .set("sprites", directions=directions, sprite_size=size, animation=-1))
    pipe = Pipeline(b.gpu)
    try:
        pipe.set_scene(b.default_scene())
        render_sheet(pipe, p, "bench")                      # warm-up: shaders, uploads
        best = best_w = float("inf")
        load0 = loadavg()
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(reps):
                t = time.perf_counter()
                sheet = render_sheet(pipe, p, "bench")
                best = min(best, time.perf_counter() - t)
                t = time.perf_counter()
                write_formats(sheet, Path(tmp) / "s.png", p, ["png", "aseprite", "gif"])
                best_w = min(best_w, time.perf_counter() - t)
        n = len(sheet.frames)
    finally:
        pipe.release()
    row = {"sprite_size": size, "pixel_size": 2, "frames": n,
           "ms_per_frame": 1000.0 * best / n, "write_ms_per_frame": 1000.0 * best_w / n,
           "load_before": load0, "load_after": loadavg()}
    b.say(f"sprites: {row['ms_per_frame']:.1f} ms per {size}x{size} frame, files "
          f"{row['write_ms_per_frame']:.1f} ms per frame")
    return row


def _batch(folder: Path, out: Path, jobs: int) -> dict:
    env = dict(os.environ)
    load0 = loadavg()
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "pixelview", "sprites", str(folder), "-o",
                        str(out), "--jobs", str(jobs), *BATCH_ARGS], capture_output=True,
                       text=True, env=env)
    dt = time.perf_counter() - t
    return {"jobs": jobs, "seconds": dt, "ok": r.returncode == 0,
            "load_before": load0, "load_after": loadavg()}


def batch_rates(b, models_dir: Path, batches: int = 2, limit: int | None = None,
                copies: int = 2) -> dict:
    present = [m for m in BATCH_MODELS if (models_dir / m).is_file()][:limit]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "models"
        folder.mkdir()
        for copy in range(copies):          # a batch of a realistic size: each model twice
            for m in present:
                name = Path(m).name if copy == 0 else f"{Path(m).stem}-{copy}{Path(m).suffix}"
                (folder / name).symlink_to(models_dir / m)
        runs = []
        for k in range(batches):
            for jobs in ((1, 2) if k % 2 == 0 else (2, 1)):
                r = _batch(folder, Path(tmp) / f"out{k}{jobs}", jobs)
                runs.append(r)
                b.say(f"sprites batch --jobs {jobs}: {r['seconds']:.1f} s "
                      f"(load {r['load_before']:.2f} -> {r['load_after']:.2f})")
    best = {j: min((r for r in runs if r["jobs"] == j), key=lambda r: r["seconds"])
            for j in (1, 2)}
    n_models = copies * len(present)
    per_min = {j: 60.0 * n_models / best[j]["seconds"] for j in (1, 2)}
    return {"models": [Path(m).name for m in present], "copies": copies, "args": list(BATCH_ARGS), "runs": runs,
            "models_per_minute": {str(j): per_min[j] for j in (1, 2)},
            "speedup": per_min[2] / per_min[1], "cores": os.cpu_count()}


def sprite_rows(b) -> dict:
    quick = b.cases.quick
    res = {"frame": frame_time(b, directions=2 if quick else 8, reps=1 if quick else 3)}
    models = testdata_dir()
    if models is not None:
        res["batch"] = batch_rates(b, models, batches=1 if quick else 2,
                                   limit=2 if quick else None, copies=1 if quick else 2)
    return res


def sprites_block(res: dict) -> str | None:
    """The report's section."""
    s = res.get("sprites")
    if not s:
        return None
    f = s["frame"]
    lines = [
        "## Sprites (issue 11)",
        "",
        f"Time per sprite frame at {f['sprite_size']}x{f['sprite_size']} (PixelSize "
        f"{f['pixel_size']}: a {2 * f['sprite_size']}x{2 * f['sprite_size']} render through the "
        f"whole chain, the bundled scene, {f['frames']} frames, best of the sheets): "
        f"**{f['ms_per_frame']:.1f} ms** per frame to render, "
        f"{f['write_ms_per_frame']:.1f} ms per frame to write png + aseprite + gif "
        f"(load {f['load_before']:.2f} / {f['load_after']:.2f}).",
    ]
    bt = s.get("batch")
    if bt:
        mpm = bt["models_per_minute"]
        lines += [
            "",
            f"Folder batch, `pixelview sprites FOLDER {' '.join(bt['args'])} --jobs N`, "
            f"{len(bt['models'])} shared test models ({', '.join(bt['models'])})"
            + (f", each {bt['copies']} times ({bt['copies'] * len(bt['models'])} models)"
               if bt.get("copies", 1) > 1 else "")
            + f", a real process per run, {bt['cores']} cores; best of each, runs alternating:",
            "",
            "| jobs | models / minute | runs: wall s (load before / after) |",
            "|---|---|---|",
        ]
        for j in ("1", "2"):
            runs = ", ".join(f"{r['seconds']:.1f} ({r['load_before']:.2f} / "
                             f"{r['load_after']:.2f})"
                             for r in bt["runs"]
                             if str(r["jobs"]) == j)
            lines.append(f"| {j} | {mpm[j]:.1f} | {runs} |")
        loads = [v for r in bt["runs"] for v in (r["load_before"], r["load_after"])]
        met = bt["speedup"] >= 1.7
        lines += ["", f"Speed-up with 2 jobs: **{bt['speedup']:.2f}x** (goal >= 1.7x on 2 idle "
                      f"cores: {'met' if met else '**not met on this run**'})."]
        if min(loads) > 0.5 * bt["cores"]:
            lines.append(
                f"The cores were not idle: the load average stayed {min(loads):.1f}-"
                f"{max(loads):.1f} on {bt['cores']} cores (other processes wanting "
                f"{min(loads) / bt['cores']:.1f}-{max(loads) / bt['cores']:.1f}x the machine), "
                "so the ratio says as much about what the other processes left as about the "
                "two-core scaling.")
    return "\n".join(lines)
