"""``docs/benchmarks.md`` from the benchmark's results (the JSON file holds every number; the
page holds the tables, the plots and what they say)."""

from __future__ import annotations

from . import cases as C, report_needs
from .animation_rows import animation_block
from .art import art_block
from .sprites import sprites_block


def _ms(v) -> str:
    if v is None:
        return "-"
    return f"{v:.1f}" if v >= 10 else f"{v:.2f}"


def _pct(v, digits=2) -> str:
    return "-" if v is None else f"{100 * v:.{digits}f} %"


def _mib(b) -> str:
    return "-" if b is None else f"{b / 2**20:.1f}"


def _table(head: list, rows: list) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _row_total(r) -> str:
    t = r["total"]
    return f"{_ms(t['median_ms'])} ({_ms(t['iqr_ms'])})"


def _passes_str(pp: dict) -> str:
    return ", ".join(f"{k} {_ms(v)}" for k, v in pp.items())


def machine_block(res: dict) -> str:
    m = res["machine"]
    lines = [
        f"- command: `{res['command']}`",
        f"- date: {res['date']}; wall time of the run {res['run_seconds']:.0f} s",
        f"- machine: {m['cpu']}, {m['cores']} cores ({m['cores_usable']} usable), "
        f"{_mib(m['ram_bytes'])} MiB RAM; {m['os']}",
        f"- renderer: `{m['gl_renderer']}`; vendor `{m['gl_vendor']}`; driver / GL version "
        f"`{m['gl_version']}` (chain uses GLSL {m['gl_version_used']}); "
        f"LP_NUM_THREADS {m['LP_NUM_THREADS']}",
        f"- Python {m['python']}, numpy {m['numpy']}, moderngl {m['moderngl']}, OpenCV "
        f"{m['opencv']} ({m['opencv_threads']} threads)",
        f"- load average (1 min) at start {res['load_start']:.2f}, at end {res['load_end']:.2f}; "
        "every row records it before and after in bench.json",
        f"- method: {res['cases']['warmup']} warm-up frames, then {res['cases']['frames']} timed "
        "frames, each ending in `ctx.finish()` inside the timed region; median and IQR of wall "
        f"time (CPU time of the process beside it); {res['cases']['batches']} sweep(s) over all "
        "the rows of a section, each row keeping its batch with the lowest median (other "
        "processes only add time, and a row's batches lie minutes apart; every batch's median "
        "is in the JSON); per-pass times from "
        f"{res['cases']['pass_frames']} more frames with `ctx.finish()` after every pass "
        "(serialised, so they add up to more than the pipelined frame); a fresh pipeline per "
        "row; scenes deterministic (no random input).",
    ]
    return "\n".join(lines)


def _val(v, unit) -> str:
    if unit == "ms":
        return f"{_ms(v)} ms"
    if unit == "share":
        return f"{100 * v:.1f} %"
    return f"{v:.2f}x"


def goals_block(res: dict) -> str:
    rows = []
    for g in res.get("goals", []):
        rows.append([g["goal"], _val(g["value"], g["unit"]),
                     ("<= " if g["at_most"] else ">= ") + _val(g["target"], g["unit"]),
                     "met" if g["met"] else f"**missed** by {g['off_by']:.2f}x"])
    return _table(["goal", "measured", "target", "result"], rows)


def passes_block(res: dict) -> str:
    rows = []
    for r in res.get("passes", []):
        rows.append([f"{r['size'][0]}x{r['size'][1]}" + (" close-up" if r.get("close_up") else ""),
                     r["P"], r["path"], _pct(r["coverage"], 1), _row_total(r),
                     _ms(r["total"]["cpu_median_ms"]), _passes_str(r["passes"]),
                     _mib(r["gpu_bytes"]), _mib(r["rss_bytes"])])
    return _table(["size", "P", "path", "covered", "frame ms (IQR)", "CPU ms",
                   "per pass ms (each finished)", "GPU MiB", "RSS MiB"], rows)


def lights_block(res: dict) -> str:
    rows = []
    by = {}
    for r in res.get("lights", []):
        by.setdefault(r["lights"], {})[r["path"]] = r
    base = {p: by[min(by)][p]["total"]["median_ms"] for p in C.PATHS if by and p in by[min(by)]}
    for n in sorted(by):
        pa, fa = by[n].get("paper"), by[n].get("fast")
        paper = C.PAPER_TABLE2.get(n, (None, None))
        rows.append([n, _row_total(pa) if pa else "-",
                     f"{pa['total']['median_ms'] / base['paper']:.2f}x" if pa else "-",
                     _row_total(fa) if fa else "-",
                     f"{fa['total']['median_ms'] / base['fast']:.2f}x" if fa else "-",
                     _ms(paper[1]), f"{paper[1] / C.PAPER_TABLE2[1][1]:.2f}x" if paper[1] else "-",
                     _ms(paper[0]), _ms(pa["passes"].get("lighting")) if pa else "-",
                     _mib(pa["gpu_bytes"]) if pa else "-", _mib(pa["rss_bytes"]) if pa else "-"])
    return _table(["lights", "paper path ms (IQR)", "vs 1 light", "fast path ms (IQR)",
                   "vs 1 light", "paper GPU ms", "vs 1 light", "paper CPU ms",
                   "our lighting pass ms", "GPU MiB", "RSS MiB"], rows)


def triangles_block(res: dict) -> str:
    rows = []
    by = {}
    for r in res.get("triangles", []):
        by.setdefault((r["model"], r["triangles"]), {})[r["path"]] = r
    for (model, tris), d in sorted(by.items(), key=lambda kv: kv[0][1]):
        pa, fa = d.get("paper"), d.get("fast")
        any_r = pa or fa
        b = any_r["bin"]
        rows.append([model, tris, f"{b[0]}-{b[1]}" if b else "-", _pct(any_r["coverage"], 1),
                     _row_total(pa) if pa else "-", _ms(pa["passes"].get("gbuffer")) if pa else "-",
                     _row_total(fa) if fa else "-", _ms(any_r["paper_gpu_ms"]),
                     _ms(any_r["paper_cpu_ms"]), _mib(pa["gpu_bytes"]) if pa else "-",
                     _mib(pa["rss_bytes"]) if pa else "-"])
    return _table(["mesh", "triangles", "paper bin", "covered", "paper path ms (IQR)",
                   "G-buffer pass ms", "fast path ms (IQR)", "paper GPU ms (bin)",
                   "paper CPU ms (bin)", "GPU MiB", "RSS MiB"], rows)


def accuracy_block(res: dict) -> str:
    acc = res.get("accuracy")
    if not acc:
        return "(not run)"
    rows = []
    for r in acc["rows"]:
        e = r["errors"]
        psnr = "identical" if e["identical"] else f"{e['psnr_db']:.1f}"
        hy = r["passes"].get("hysteresis")
        near = ("-" if e.get("outline_near_precision") is None else
                f"{100 * e['outline_near_precision']:.0f} / {100 * e['outline_near_recall']:.0f} %")
        rows.append([r["knob"], _row_total(r), _ms(hy), psnr, e["max_abs"],
                     _pct(e["pixels_differing"], 3), _pct(e["edge_mismatch"], 3),
                     _pct(e["outline_mismatch"], 3), near,
                     "-" if e["subpixel_bias_px"] is None else f"{e['subpixel_bias_px']:+.4f}",
                     "-" if e["subpixel_mae_px"] is None else f"{e['subpixel_mae_px']:.4f}",
                     r["what"]])
    return _table(["setting", "frame ms (IQR)", "hysteresis ms", "PSNR dB", "max abs (codes)",
                   "pixels differing", "edge-pixel mismatch", "outline-block mismatch",
                   "outline within 1 block (precision / recall)", "sub-pixel bias px",
                   "sub-pixel MAE px", "what"], rows)


def opencv_block(res: dict) -> str:
    cv = res.get("opencv")
    if not cv:
        return "(not run)"
    g = cv["gpu_post_chain"]["median_ms"]

    def line(label, key):
        v = cv[key]
        return [label, _ms(v["median_ms"]), _ms(v["iqr_ms"]), f"{v['median_ms'] / g:.2f}x"]

    rows = [line("GPU post chain, stages 2-10 on the frame in GPU memory (`restylize`)",
                 "gpu_post_chain"),
            line("GPU post chain with the upload of the frame (`stylize`)",
                 "gpu_stylize_with_upload"),
            line("OpenCV + numpy CPU chain", "opencv_post_chain"),
            line("numpy float64 reference", "numpy_reference"),
            line("GPU full render (G-buffer + lighting + post chain)", "gpu_full_render")]
    t = _table(["chain", "ms per frame (median)", "IQR", "time / GPU post chain"], rows)
    ag = cv["agreement"]
    g_psnr = [a["gpu_vs_reference"]["psnr_db"] for a in ag]
    o_psnr = [a["opencv_vs_reference"]["psnr_db"] for a in ag]
    fmt = lambda v: "identical" if v is None else f"{v:.1f} dB"  # noqa: E731
    t += ("\n\nAgreement with the float64 reference on the same frames: GPU final image "
          + ", ".join(fmt(v) for v in g_psnr) + "; edge-pixel mismatch "
          + ", ".join(_pct(a["gpu_edge_mismatch"], 3) for a in ag)
          + ". OpenCV chain: " + ", ".join(fmt(v) for v in o_psnr) + "; edge-pixel mismatch "
          + ", ".join(_pct(a["opencv_edge_mismatch"], 2) for a in ag) + ".")
    return t


def scaling_block(res: dict) -> str:
    sc = res.get("scaling")
    if not sc:
        return "(not run)"
    f = sc["fits"]
    lines = []
    names = {"ms_per_megapixel": "ms per megapixel", "ms_per_light": "ms per light",
             "ms_per_1k_triangles": "ms per 1000 triangles"}
    rows = []
    for k, v in f.items():
        path, what = k.split("_", 1)
        rows.append([path, names.get(what, what), f"{v['slope']:.4g}", f"{v['intercept']:.3g}",
                     v["r2"]])
    lines.append(_table(["path", "fitted cost", "slope", "intercept ms", "R^2"], rows))
    bw = sc["bandwidth"]
    lines.append(f"\nMeasured memory bandwidth (numpy, one thread, {bw['buffer_MiB']} MiB "
                 f"buffers): copy {bw['copy_GBps']:.1f} GB/s (read + write), fill "
                 f"{bw['fill_GBps']:.1f} GB/s.\n")
    rows = []
    for r in sc["floors"]:
        ratio = (r["measured_ms"] / r["floor_ms"]) if r["measured_ms"] and r["floor_ms"] else None
        rows.append([f"{r['size'][0]}x{r['size'][1]}", r["path"], f"{r['bytes'] / 1e6:.1f}",
                     _ms(r["floor_ms"]), _ms(r["measured_ms"]),
                     "-" if ratio is None else f"{ratio:.1f}x"])
    lines.append(_table(["size", "path", "MB moved per frame", "bandwidth floor ms",
                         "measured ms", "measured / floor"], rows))
    return "\n".join(lines)


def memory_block(res: dict) -> str:
    mf = res.get("scaling", {}).get("memory_fits", {})
    if not mf:
        return ""
    rows = []
    for k, v in mf.items():
        path, rest = k.split("_", 1)
        what = "GPU bytes" if rest.startswith("gpu") else "process RSS"
        per = rest.split("_bytes_")[1].replace("_", " ")
        rows.append([path, what, per, f"{v['slope']:.4g}", f"{v['intercept'] / 2**20:.1f}",
                     v["r2"]])
    return _table(["path", "memory", "growth", "bytes per unit (slope)", "intercept MiB",
                   "R^2 of the linear fit"], rows)


def viewer_block(res: dict) -> str:
    # load: the 1-minute load average before / after the row's timed frames
    rows = [[r["label"], f"{r['window'][0]}x{r['window'][1]}",
             f"{r['render_size'][0]}x{r['render_size'][1]}" if r.get("render_size") else "-",
             f"{r['total']['median_ms']:.1f} ({r['total']['iqr_ms']:.1f})", f"{r['fps']:.1f}",
             f"{r['total'].get('load_before', float('nan')):.2f} / "
             f"{r['total'].get('load_after', float('nan')):.2f}"]
            for r in res.get("viewer", [])]
    if not rows:
        return "(not measured in this run)"
    return _table(["chain", "window", "render size", "frame ms (IQR)", "FPS",
                   "load before / after"], rows)


def write(res: dict, plots: list[str], analysis: str) -> str:
    cs = res["cases"]
    img = lambda n: f"![{n}](bench/{n})" if n in plots else ""  # noqa: E731
    parts = [
        "# Benchmarks",
        "",
        "Generated by `pixelview bench` (`pixelview/bench/`); every number below, and more, is "
        "in [`bench/bench.json`](bench/bench.json). Do not edit by hand: rerun the command.",
        "",
        machine_block(res),
        "",
        "Scenes: the bundled default scene (`assets/default_scene.glb`, "
        f"{res.get('default_triangles', '?')} triangles) unless a row says otherwise; chain "
        "defaults except the row's size, PixelSize and light count (1 light unless stated). "
        "The *paper path* runs every stage at full resolution (exact hysteresis, fp32); the "
        "*fast path* is `lighting.resolution = block` (G-buffer, lighting and Canny on the block "
        "grid). The paper's numbers are from an RTX 2060 / Ryzen 7 4800H at an unstated "
        "resolution; ours are from the machine above, where the GPU is llvmpipe, a software "
        "rasteriser on the CPU.",
        "",
        "## Goals (issue 4; issue 13's level-of-detail and viewer goals at the end)",
        "",
        goals_block(res),
        "",
        analysis,
        "",
        f"## Per pass and total ({len(res.get('passes', []))} rows)",
        "",
        passes_block(res),
        "",
        img("passes.png"),
        "",
        "## Table 2: lights against time",
        "",
        f"{cs['main_size'][0]}x{cs['main_size'][1]}, PixelSize {cs['main_P']}, default scene.",
        "",
        lights_block(res),
        "",
        img("lights.png"),
        "",
        "## Table 1: triangles against time",
        "",
        f"{cs['main_size'][0]}x{cs['main_size'][1]}, PixelSize {cs['main_P']}, 1 light. "
        "Generated spheres (same size and colour in every bin) and the real models of "
        "`shared/testdata/models` that are present.",
        "",
        triangles_block(res),
        "",
        img("triangles.png"),
        "",
        "## Memory",
        "",
        "GPU bytes = textures and buffers alive on the context, counted by "
        "`gpu.tracker` (the pipeline's targets, the scene upload, shared tables); RSS = the "
        "process's resident set (on llvmpipe the \"GPU\" memory is process memory, so RSS "
        "contains it). Both are in the tables above; the plot shows them against pixels, lights "
        "and triangles. Linear fits (the paper claims linear growth with triangles and "
        "lights):",
        "",
        memory_block(res),
        "",
        img("memory.png"),
        "",
        "## Speed against error",
        "",
        f"Default scene at {res['accuracy']['size'][0]}x{res['accuracy']['size'][1]}, "
        f"PixelSize {res['accuracy']['P']}, 1 light. The truth is the float64 reference "
        "(`pixelview.reference`) run from the G-buffer the GPU rasterised for the paper path "
        "(the reference has no rasteriser), with every approximation knob at its exact setting "
        "(Gaussian rows: the reference uses the same kernel, so their error is the GPU's "
        "arithmetic only; the no-sub-pixel row is judged against the reference with eq. 8). Edge-pixel mismatch = differing edge pixels / reference edge pixels "
        "(full-resolution edge maps only); outline-block mismatch = differing outline blocks / "
        "reference outline blocks (every setting); within 1 block: the share of the GPU's outline "
        "blocks that lie on or next to a reference outline block (precision), and of the "
        "reference's that lie on or next to one of the GPU's (recall); sub-pixel bias and MAE "
        "over the pixels that "
        "are edges in both (GPU offset - reference offset along the gradient's axis)."
        if res.get("accuracy") else "",
        "",
        accuracy_block(res),
        "",
        img("speed_error.png"),
        "",
        "## Side by side: GPU chain, OpenCV, numpy reference",
        "",
        "The same display images (the default scene's lit frame from "
        f"{len(res['opencv']['yaws']) if res.get('opencv') else 0} camera angles) through "
        "our GPU post chain (`Pipeline.stylize`), a CPU chain of OpenCV primitives "
        "(`pixelview/bench/opencv_chain.py`: cv2.GaussianBlur, cv2.Canny, cv2.resize, a numpy "
        "Bayer dither) and the numpy float64 reference (`reference.chain.post_chain`). "
        "OpenCV's Canny needs 8-bit input and has no sub-pixel step, so its output differs "
        "slightly; the agreement line gives by how much.",
        "",
        opencv_block(res),
        "",
        img("opencv.png"),
        "",
        "## Scaling and the bandwidth floor",
        "",
        "Least-squares fits of the frame time against megapixels (PixelSize "
        f"{cs['main_P']}), lights and triangles (generated spheres). The floor is the "
        "frame's compulsory memory traffic (`pixelview/bench/traffic.py`: each texture a pass "
        "samples read once, each target written once) over the measured bandwidth.",
        "",
        scaling_block(res),
        "",
        img("scaling.png"),
        "",
        "## The viewer (issue 3)",
        "",
        "Frames per second of the viewer with the parameter panel and the statistics overlay "
        "open, window 1280x720, the bundled scene: the same `ViewerCore` the window runs "
        "(`pixelview/bench/viewer.py`: chain, panel, overlay, our ImGui renderer) drawing into "
        "an offscreen framebuffer; only the window system's swap is left out. The render size "
        "is the image area beside the panel. On a software renderer the viewer starts on the "
        "fast path; the panel switches to the paper path.",
        "",
        viewer_block(res),
        "",
        report_needs.viewer_present_note(res),
        "",
        report_needs.present_block(res),
        "",
        report_needs.unused_block(res),
        "",
        report_needs.lod_block(res),
        "",
        sprites_block(res),
        "",
        animation_block(res),
        "",
        art_block(res),
        "",
    ]
    if not plots:
        parts.append("(no plots: asked for with --no-plots)" if res.get("no_plots") else
                     "(matplotlib is not installed: no plots; `pip install -e '.[bench]'`)")
    return "\n".join(p for p in parts if p is not None) + "\n"
