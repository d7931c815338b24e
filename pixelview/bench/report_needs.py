"""The report's sections of issue 13 ("model only what a scene needs"): the path to the screen
and the level of detail. Plain functions of the results dict, as ``report``."""

from __future__ import annotations
from .unused import PASSES


def _table(head: list, rows: list) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _t(t: dict) -> str:
    return f"{t['median_ms']:.2f} ({t['iqr_ms']:.2f})"


def _load(rows) -> str:
    vals = [v for r in rows for v in (r.get("load_before"), r.get("load_after"))
            if v is not None]
    return f"{min(vals):.2f}-{max(vals):.2f}" if vals else "-"


def present_block(res: dict) -> str | None:
    rows = res.get("present")
    if not rows:
        return None
    body = [[r["path"], f"{r['size'][0]}x{r['size'][1]}", r["P"],
             f"{_t(r['gpu'])}; CPU {r['gpu']['cpu_median_ms']:.2f}",
             f"{_t(r['blocks'])}; CPU {r['blocks']['cpu_median_ms']:.2f}",
             f"{r['speedup']:.2f}x", "yes" if r["identical"] else "**no**",
             f"{r['load_before']:.2f} / {r['load_after']:.2f}"] for r in rows]
    return "\n".join([
        "## The path to the screen (issue 13)",
        "",
        "A frame and its 8-bit final image, headless: the chain's W x H upscale pass and a W x H "
        "read-back (`present = gpu`, the old path) against the block image read back and "
        "repeated P x P times on the CPU (`present = blocks`, what `pixelview render` and a "
        "viewer screenshot do now); the two ways alternate in batches, each keeping its best "
        "batch. The viewer draws the block image into the window with one nearest-neighbour "
        "draw (the viewer section's rows).",
        "",
        _table(["path", "size", "P", "upscale pass + read ms (IQR)",
                "blocks + CPU upscale ms (IQR)", "speed-up", "same bytes", "load before / after"],
               body),
    ])


def unused_block(res: dict) -> str | None:
    rows = res.get("unused")
    if not rows:
        return None

    def passes(r, key):
        p = r[f"passes_{key}"]
        return " / ".join(f"{p[n]:.2f}" if n in p else "-" for n in PASSES)

    body = [[r["path"], f"{r['size'][0]}x{r['size'][1]}", r["P"], _t(r["on"]), _t(r["off"]),
             f"{r['ratio']:.2f}x", passes(r, "on"), passes(r, "off"),
             "yes" if r["identical"] else "**no**",
             f"{r['load_before']:.2f} / {r['load_after']:.2f}"] for r in rows]
    return "\n".join([
        "## Only used work (issue 13)",
        "",
        "The frame with `RenderRequest.skip_unused` on (the default: blur, Sobel and NMS shade "
        "only the spans of 16 x 16 tiles near covered pixels) and off (every pixel), the default "
        "scene, 1 light; the two alternate in batches, each keeping its best. Per-pass ms from "
        "frames with a `ctx.finish()` after each pass. Same bytes: every stage of the frame.",
        "",
        _table(["path", "size", "P", "skip on ms (IQR)", "skip off ms (IQR)", "ratio",
                "on: " + " / ".join(PASSES), "off: " + " / ".join(PASSES), "same bytes",
                "load before / after"], body),
    ])


def viewer_present_note(res: dict) -> str | None:
    rows = res.get("viewer") or []
    new = next((r for r in rows if r.get("present") == "blocks"
                and "fast" in r["label"]), None)
    old = next((r for r in rows if r.get("present") == "gpu" and "fast" in r["label"]), None)
    if not (new and old):
        return None
    return (f"Viewer, fast path, the same run: {new['fps']:.1f} FPS drawing the block image "
            f"against {old['fps']:.1f} FPS with the old upscale pass "
            f"({new['fps'] / old['fps']:.2f}x); load {_load([new['total'], old['total']])}.")


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def _turns(ratio) -> str:
    """The frame-by-frame ratio of a LOD row's goal setting (``lod_rows.paired``), if any."""
    return "" if ratio is None else f"; in turn **{ratio:.2f}x**"


def lod_block(res: dict) -> str | None:
    lod = res.get("lod")
    if not lod or not lod.get("rows"):
        return None
    body = []
    for r in lod["rows"]:
        base = r["settings"][0]["total"]["median_ms"]
        yard = r.get("sphere_total")           # the sphere, timed in the row's batches
        ref = yard["median_ms"] if yard else None
        ref_cpu = yard["cpu_median_ms"] if yard else None
        twin = r.get("matched_total")          # ... with the model's material, same batches
        for s in r["settings"]:
            t = s["total"]
            e = s["errors"]
            body.append([
                r["model"], r["path"],
                "off" if s["error_blocks"] is None else f"on, {s['error_blocks']:g}",
                f"{r['triangles']:,} / {s['drawn']:,}", _t(t),
                f"{t['cpu_median_ms']:.2f}",
                f"{t['median_ms'] / base:.2f}x",
                f"{t['median_ms'] / ref:.2f}x / {t['cpu_median_ms'] / ref_cpu:.2f}x"
                + _turns(s.get("paired_vs_sphere")) if ref else "-",
                f"{t['median_ms'] / twin['median_ms']:.2f}x"
                + _turns(s.get("paired_vs_matched")) if twin else "same",
                "identical" if e["identical"] else f"{e['psnr_db']:.1f}",
                f"{_pct(s.get('outline_near_precision'))} / "
                f"{_pct(s.get('outline_near_recall'))}",
                f"{t['load_before']:.2f} / {t['load_after']:.2f}"])
    return "\n".join([
        "## Level of detail (issue 13)",
        "",
        f"{lod['size'][0]}x{lod['size'][1]}, PixelSize {lod['P']}, 1 light, chain defaults; "
        "`lod.mode = on` at each error bound (blocks) against the full mesh (`off`) on the same "
        "path: the frame (levels built beforehand, off the timed frames), the triangles drawn, "
        "the final image's PSNR against the full mesh's, and the outline blocks within one "
        "block of the full mesh's (precision / recall, %). The ~1k-triangle sphere is the "
        "goals' yardstick: each row's settings and the sphere on the same path alternate in "
        "batches (each keeps its best), so 'vs 1k sphere' is a ratio within the row's batches. "
        "'vs sphere, same material': the same sphere with the model's material (double-sided, "
        "texture), timed in the same batches, for a model whose material costs more per "
        "triangle on llvmpipe than the sphere's ('same': it does not). 'in turn': the default "
        "bound's frame against the sphere's rendered alternately frame by frame (30 rounds, "
        "the median of the per-round ratios), steadier under other processes' load than the "
        "ratio of batch medians, and what the goals table uses. "
        "CPU ms = this process's CPU time per frame (llvmpipe's threads included), which "
        "other processes on the machine disturb much less than wall time.",
        "",
        _table(["model", "path", "LOD (blocks)", "triangles / drawn", "frame ms (IQR)",
                "CPU ms", "vs off", "vs 1k sphere (wall / CPU)", "vs sphere, same material",
                "PSNR dB vs off",
                "outline P / R within 1 block", "load before / after"], body),
    ])
