"""The pixel-art section of ``pixelview bench`` (issue 20; docs/lines.md, docs/benchmarks.md):
for every shared animated model (testdata/models/animated), 8 directions, every clip at 12 fps,
64-pixel sprites (PixelSize 2), per shipped style: orphans (% of opaque pixels, per frame),
L-corner share and one-pixel share of the line pixels, silhouette closure, distinct colours
(bench/art_metrics.py, on the sheet and its ``lines`` buffer), and the sheet's time against the
same style without the new stages (``art`` at its defaults).

    pixelview bench --only art [--quick]       (quick: the first two models, 4 directions)
    python -m pixelview.bench.art [MODEL_SUBSTRING ...] [--no-timing | --timing-only] [OUT.json]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from ..chain.pipeline import Pipeline
from ..gpu.context import GPU
from ..params_art import ArtParams
from ..scene.readers.load import load_scene
from ..sprites.render import SPRITE_DEFAULTS, render_sheet
from ..styles import apply_style, names
from . import art_metrics as M
from .scenes import testdata_dir
from .timing import loadavg

DIRECTIONS, FPS, SPRITE, PIXEL = 8, 12.0, 64, 2
MODEL_EXT = (".glb", ".gltf")


def animated_models(root: Path | None) -> list[Path]:
    if root is None:
        return []
    out = []
    for d in sorted((root / "animated").iterdir()):
        files = sorted(p for p in d.rglob("*") if p.suffix.lower() in MODEL_EXT)
        if files:
            out.append(files[0])
    return out


def sheet_params(style: str, directions: int = DIRECTIONS, art_off: bool = False,
                 quick: bool = False):
    p = apply_style(style).apply(SPRITE_DEFAULTS).set("pixelate", pixel_size=PIXEL).set(
        "sprites", directions=directions, sprite_size=SPRITE, clips="all", fps=FPS)
    if quick:
        p = p.set("sprites", clips="", fps=0.0, frames=2)
    return p.replace(art=ArtParams()) if art_off else p


def sheet_rows(sheet) -> list[dict]:
    """``sprite_metrics`` of every frame of a sheet rendered with its buffers."""
    rows = []
    for fr in sheet.frames:
        x, y, w, h = fr.rect
        img = sheet.image[y:y + h, x:x + w]
        lines = sheet.buffers["lines"][y:y + h, x:x + w] > 0
        rows.append(M.sprite_metrics(img, lines))
    return rows


def timing_params(p):
    """A short sheet for the time ratio: the model's first clip, 2 frames a direction."""
    return p.set("sprites", clips="", fps=0.0, frames=2)


def time_ratio(pipe, p, base, reps: int = 3) -> tuple[float, float, int]:
    """(ms per frame of ``p``, its ratio to ``base``): the two sheets alternately, the best
    of ``reps`` each (other processes only ever add time), no buffers read back."""
    best = {"p": float("inf"), "b": float("inf")}
    n = 1
    for _ in range(reps):
        for k, q in (("b", base), ("p", p)):
            t = time.perf_counter()
            sheet = render_sheet(pipe, q, "bench", want_buffers=False)
            best[k] = min(best[k], time.perf_counter() - t)
            n = len(sheet.frames)
    return 1000.0 * best["p"] / n, best["p"] / best["b"], n


def measure_model(pipe, path: Path, styles, directions: int, metrics: bool = True,
                  timing: bool = True, quick: bool = False) -> list[dict]:
    pipe.set_scene(load_scene(path))
    out = []
    for style in styles:
        p = sheet_params(style, directions, quick=quick)
        base = sheet_params(style, directions, art_off=True, quick=quick)
        row = {"model": path.parent.name, "style": style}
        if metrics:
            rows = sheet_rows(render_sheet(pipe, p, "bench", want_buffers=True))
            row.update(M.summary(rows))
        if timing:
            tp, tb = timing_params(p), timing_params(base)
            render_sheet(pipe, tb, "bench", want_buffers=False)       # warm-up: programs
            render_sheet(pipe, tp, "bench", want_buffers=False)
            ms, ratio, n = time_ratio(pipe, tp, tb)
            row.update(ms_per_frame=ms, time_ratio=ratio, timed_frames=n)
        out.append(row)
    return out


def art_rows(b=None, quick: bool = False, only=(), metrics: bool = True,
             timing: bool = True) -> dict:

    models = animated_models(testdata_dir())
    if only:
        models = [m for m in models if any(s in str(m) for s in only)]
    directions = DIRECTIONS
    if quick:           # the same code path, small: one model, 2 directions, 2 frames a clip
        models, directions = models[:1], 2
    gpu = b.gpu if b is not None else GPU.headless()
    pipe = Pipeline(gpu)
    rows, load0 = [], loadavg()
    try:
        for m in models:
            try:
                rows += measure_model(pipe, m, names(), directions, metrics, timing, quick)
            except Exception as e:    # noqa: BLE001 - a model the chain refuses: say so, go on
                rows.append({"model": m.parent.name, "error": f"{type(e).__name__}: {e}"})
            if b is not None:
                b.say(f"art: {m.parent.name}")
    finally:
        pipe.release()
        if b is None:
            gpu.release()
    return {"rows": rows, "directions": directions, "fps": FPS, "sprite_size": SPRITE,
            "pixel_size": PIXEL, "load_before": load0, "load_after": loadavg(),
            "styles": list(names())}


def by_style(res: dict) -> list[dict]:
    """The rows summed per style (weighted by frames)."""
    out = []
    for style in res["styles"]:
        rs = [r for r in res["rows"] if r.get("style") == style and "frames" in r]
        if not rs:
            continue
        n = sum(r["frames"] for r in rs)

        def w(k):
            return sum(r.get(k, 0.0) * r["frames"] for r in rs) / n

        out.append({"style": style, "models": len(rs), "frames": n,
                    "orphans_pct": w("orphans_pct"), "orphans_per_frame": w("orphans_per_frame"),
                    "fill_orphans_pct": w("fill_orphans_pct"),
                    "off_diagonal_pct": w("off_diagonal_pct"),
                    "diagonal_share_pct": w("diagonal_share_pct"),
                    "l_corner_pct": w("l_corner_pct"), "one_pixel_pct": w("one_pixel_pct"),
                    "closure_pct": w("closure_pct"),
                    "colors_max": max(r["colors_max"] for r in rs),
                    "time_ratio_max": max((r.get("time_ratio", np.nan) for r in rs)),
                    "time_ratio_median": float(np.median([r.get("time_ratio", np.nan)
                                                          for r in rs]))})
    return out


def markdown(res: dict) -> str:
    head = ("| style | models | frames | orphans % | orphans / frame | fill orphans % | "
            "orphans off diagonal lines % | diagonal share of orphans % | "
            "L-corners % | 1-px % | closure % | colours (max) | time ratio (median / max) |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    body = "".join(
        f"| {r['style']} | {r['models']} | {r['frames']} | {r['orphans_pct']:.2f} | "
        f"{r['orphans_per_frame']:.1f} | {r['fill_orphans_pct']:.2f} | "
        f"{r['off_diagonal_pct']:.2f} | {r['diagonal_share_pct']:.1f} | "
        f"{r['l_corner_pct']:.1f} | {r['one_pixel_pct']:.1f} | "
        f"{r['closure_pct']:.1f} | {r['colors_max']} | {r['time_ratio_median']:.2f} / "
        f"{r['time_ratio_max']:.2f} |\n" for r in by_style(res))
    per = ("\n| model | style | frames | orphans % | fill orphans % | off diagonal % | "
           "diagonal share % | L-corners % | closure % | ms / frame | time ratio |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in res["rows"]:
        if "error" in r:
            per += f"| {r['model']} | - | refused: {r['error']} | | | | | | | | |\n"
        else:
            per += (f"| {r['model']} | {r['style']} | {r.get('frames', '-')} | "
                    f"{r.get('orphans_pct', np.nan):.2f} | "
                    f"{r.get('fill_orphans_pct', np.nan):.2f} | "
                    f"{r.get('off_diagonal_pct', np.nan):.2f} | "
                    f"{r.get('diagonal_share_pct', np.nan):.1f} | "
                    f"{r.get('l_corner_pct', 0):.1f} | {r.get('closure_pct', 0):.1f} | "
                    f"{r.get('ms_per_frame', np.nan):.1f} | {r.get('time_ratio', np.nan):.2f} |\n")
    return head + body + per


def art_block(res: dict) -> str | None:
    """The section of docs/benchmarks.md (None where the section did not run)."""
    a = res.get("art")
    if not a or not a.get("rows"):
        return None
    return ("## Pixel art (issue 20)\n\n"
            f"`pixelview bench --only art`: every shared animated model, {a['directions']} "
            f"directions, every clip at {a['fps']:g} fps, {a['sprite_size']}-pixel sprites "
            f"(PixelSize {a['pixel_size']}), per style (docs/lines.md); time ratio: the style "
            "against the same style with the `art` stages off, on a short sheet of each model. "
            f"Load {a['load_before']} before, {a['load_after']} after.\n\n" + markdown(a))


if __name__ == "__main__":
    import json
    words = [a for a in sys.argv[1:] if not a.endswith(".json") and not a.startswith("--")]
    res = art_rows(only=tuple(words), metrics="--timing-only" not in sys.argv,
                   timing="--no-timing" not in sys.argv)
    for a in sys.argv[1:]:
        if a.endswith(".json"):
            Path(a).write_text(json.dumps(res, indent=1))
    print(f"load {res['load_before']} -> {res['load_after']}")
    print(markdown(res))
