"""The benchmark's plots (matplotlib, the ``bench`` extra): PNG files under ``<out>/bench/``.
Without matplotlib no plot is written and the report says so."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import cases as C

PASS_ORDER = ("gbuffer", "lighting", "pixelate", "gray", "blur", "sobel", "nms", "hysteresis",
              "subpixel", "geometry_edges", "outline", "dither", "final")


def available() -> bool:
    try:
        import matplotlib  # noqa: F401 - optional: may be missing
        return True
    except ImportError:
        return False


def _plt():
    import matplotlib  # heavy: matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # heavy: matplotlib
    return plt


def _save(fig, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path.name


def _log_ticks(ax, values, axis: str = "x") -> None:
    """A log axis labelled at 1-2-5 steps inside the data's range, no minor labels."""
    plt = _plt()             # pyplot's namespace holds matplotlib.ticker's locators
    v = [x for x in values if x and x > 0]
    (ax.set_xscale if axis == "x" else ax.set_yscale)("log")
    if not v:
        return
    lo, hi = min(v) / 1.5, max(v) * 1.5
    ticks = [m * 10 ** e for e in range(-3, 6) for m in (1, 2, 5) if lo <= m * 10 ** e <= hi]
    a = ax.xaxis if axis == "x" else ax.yaxis
    a.set_major_locator(plt.FixedLocator(ticks))
    a.set_major_formatter(plt.ScalarFormatter())
    a.set_minor_formatter(plt.NullFormatter())


def plot_passes(res: dict, out: Path) -> str | None:
    rows = [r for r in res.get("passes", []) if not r.get("close_up")]
    if not rows:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(13, 5.5))
    labels = [f"{r['size'][0]}x{r['size'][1]} P{r['P']} {r['path']}" for r in rows]
    names = [n for n in PASS_ORDER if any(n in r["passes"] for r in rows)]
    names += sorted({k for r in rows for k in r["passes"]} - set(names))
    bottom = np.zeros(len(rows))
    cmap = plt.get_cmap("tab20")
    for i, n in enumerate(names):
        v = np.array([r["passes"].get(n, 0.0) for r in rows])
        ax.bar(range(len(rows)), v, bottom=bottom, label=n, color=cmap(i % 20))
        bottom += v
    ax.plot(range(len(rows)), [r["total"]["median_ms"] for r in rows], "k_", markersize=18,
            label="frame (pipelined)")
    ax.set_xticks(range(len(rows)), labels, fontsize=7, rotation=40, ha="right")
    ax.set_yscale("log")
    ax.set_ylabel("ms (log)")
    ax.set_title("Per pass (each pass finished) and frame time (pipelined), default scene, 1 light")
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, out / "passes.png")


def plot_lights(res: dict, out: Path) -> str | None:
    rows = res.get("lights", [])
    if not rows:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for path, style in (("paper", "o-"), ("fast", "s-")):
        rr = [r for r in rows if r["path"] == path]
        ax.errorbar([r["lights"] for r in rr], [r["total"]["median_ms"] for r in rr],
                    yerr=[r["total"]["iqr_ms"] / 2 for r in rr], fmt=style,
                    label=f"pixelview {path} path (llvmpipe)")
    n = sorted(C.PAPER_TABLE2)
    ax.plot(n, [C.PAPER_TABLE2[k][1] for k in n], "^--", label="paper GPU (RTX 2060)")
    ax.plot(n, [C.PAPER_TABLE2[k][0] for k in n], "v--", label="paper CPU (Ryzen 7 4800H)")
    ax.set_xlabel("lights")
    ax.set_ylabel("frame ms (median, bars = IQR)")
    ax.set_title("Table 2: lights against time")
    ax.legend(fontsize=8)
    return _save(fig, out / "lights.png")


def plot_triangles(res: dict, out: Path) -> str | None:
    rows = res.get("triangles", [])
    if not rows:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for path, style in (("paper", "o"), ("fast", "s")):
        for kind, fill in (("generated sphere", True), ("model", False)):
            rr = [r for r in rows if r["path"] == path
                  and (r["model"] == "generated sphere") == (kind == "generated sphere")]
            if not rr:
                continue
            ax.plot([r["triangles"] for r in rr], [r["total"]["median_ms"] for r in rr],
                    style + ("-" if fill else ""), mfc=None if fill else "none",
                    label=f"{path} path, {kind}s")
    for (lo, hi), (_, cpu, gpu) in C.PAPER_TABLE1.items():
        x = [max(lo, 1), hi]
        ax.plot(x, [gpu, gpu], "r-", lw=2, alpha=0.6)
        ax.plot(x, [cpu, cpu], "b-", lw=2, alpha=0.4)
    ax.plot([], [], "r-", lw=2, alpha=0.6, label="paper GPU (bin)")
    ax.plot([], [], "b-", lw=2, alpha=0.4, label="paper CPU (bin)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("triangles")
    ax.set_ylabel("frame ms (median)")
    ax.set_title("Table 1: triangles against time")
    ax.legend(fontsize=7)
    return _save(fig, out / "triangles.png")


def plot_memory(res: dict, out: Path) -> str | None:
    parts = [(k, res.get(k, [])) for k in ("passes", "lights", "triangles")]
    if not any(r for _, r in parts):
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    xs = {"passes": lambda r: r["size"][0] * r["size"][1] / 1e6, "lights": lambda r: r["lights"],
          "triangles": lambda r: r["triangles"]}
    xl = {"passes": "megapixels", "lights": "lights", "triangles": "triangles"}
    for ax, (k, rows) in zip(axes, parts):
        rows = [r for r in rows if not r.get("close_up") and r.get("P", 4) in (4,)]
        for path, m in (("paper", "o"), ("fast", "s")):
            rr = sorted([r for r in rows if r["path"] == path], key=xs[k])
            if not rr:
                continue
            ax.plot([xs[k](r) for r in rr], [r["gpu_bytes"] / 2**20 for r in rr], m + "-",
                    label=f"GPU bytes ({path})")
            if rr[0].get("rss_bytes"):
                ax.plot([xs[k](r) for r in rr], [r["rss_bytes"] / 2**20 for r in rr], m + ":",
                        label=f"process RSS ({path})")
        if k == "triangles":
            ax.set_xscale("log")
        ax.set_xlabel(xl[k])
        ax.set_ylabel("MiB")
        ax.legend(fontsize=7)
    fig.suptitle("Memory: counted GPU textures + buffers, and process RSS (PixelSize 4)")
    return _save(fig, out / "memory.png")


def plot_speed_error(res: dict, out: Path) -> str | None:
    acc = res.get("accuracy")
    if not acc:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
    cmap = plt.get_cmap("tab20")
    rows = acc["rows"]
    x = [r["total"]["median_ms"] for r in rows]
    psnr = [60.0 if r["errors"]["psnr_db"] is None else min(60.0, r["errors"]["psnr_db"])
            for r in rows]
    outl = [100 * (r["errors"]["outline_mismatch"] or 0.0) for r in rows]
    for ax, y, label in ((axes[0], psnr, "PSNR of the final image against the reference, dB "
                          "(60 = identical or better)"),
                         (axes[1], outl, "outline blocks differing from the reference, % of "
                          "its outline blocks")):
        ax.scatter(x, y, c=[cmap(i % 20) for i in range(len(rows))], s=40, zorder=3)
        for i, (xi, yi) in enumerate(zip(x, y)):
            ax.annotate(str(i + 1), (xi, yi), fontsize=8, xytext=(4, 4 if i % 2 else -10),
                        textcoords="offset points")
        _log_ticks(ax, x)
        ax.set_xlabel("frame ms (median, log)")
        ax.set_ylabel(label, fontsize=9)
        ax.grid(True, alpha=0.3)
    handles = [plt.Line2D([], [], marker="o", ls="", color=cmap(i % 20),
                          label=f"{i + 1}: {r['knob']}") for i, r in enumerate(rows)]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle(f"Speed against error, {acc['size'][0]}x{acc['size'][1]} P{acc['P']}, against "
                 "the float64 reference (up and left is better on the left plot, down and left "
                 "on the right)", fontsize=10)
    fig.tight_layout(rect=(0, 0.12, 1, 0.95))
    fig.savefig(out / "speed_error.png", dpi=110)
    plt.close(fig)
    return "speed_error.png"


def plot_opencv(res: dict, out: Path) -> str | None:
    cv = res.get("opencv")
    if not cv:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    keys = [("gpu_post_chain", "GPU post chain\n(llvmpipe)"),
            ("opencv_post_chain", "OpenCV + numpy\n(CPU)"),
            ("numpy_reference", "numpy float64\nreference"),
            ("gpu_full_render", "GPU full render\n(incl. lighting)")]
    v = [cv[k]["median_ms"] for k, _ in keys]
    ax.bar(range(len(keys)), v, color=["tab:blue", "tab:orange", "tab:gray", "tab:cyan"])
    for i, x in enumerate(v):
        ax.text(i, x, f"{x:.1f}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(range(len(keys)), [lbl for _, lbl in keys], fontsize=8)
    ax.set_yscale("log")
    ax.set_ylim(bottom=1.0)
    ax.set_ylabel("ms per frame (median, log)")
    ax.set_title(f"Same frames: post chain at {cv['size'][0]}x{cv['size'][1]} P{cv['P']}")
    return _save(fig, out / "opencv.png")


def plot_scaling(res: dict, out: Path) -> str | None:
    sc = res.get("scaling")
    if not sc or not sc.get("floors"):
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for path, m in (("paper", "o"), ("fast", "s")):
        rr = [r for r in sc["floors"] if r["path"] == path]
        px = [r["size"][0] * r["size"][1] / 1e6 for r in rr]
        ax.plot(px, [r["measured_ms"] for r in rr], m + "-", label=f"measured ({path})")
        ax.plot(px, [r["floor_ms"] for r in rr], m + "--", label=f"bandwidth floor ({path})")
        f = sc["fits"].get(f"{path}_ms_per_megapixel")
        if f and px:
            xx = np.linspace(min(px), max(px), 20)
            yy = f["intercept"] + f["slope"] * xx
            ax.plot(xx[yy > 0], yy[yy > 0], ":", color="gray")
    ax.set_xlabel("megapixels (log)")
    ax.set_ylabel("frame ms (log); dotted: linear fit")
    allpx = [r["size"][0] * r["size"][1] / 1e6 for r in sc["floors"]]
    _log_ticks(ax, allpx)
    ax.set_yscale("log")
    ax.set_title(f"Scaling with pixels, PixelSize {res['cases']['main_P']} "
                 f"(bandwidth {sc['bandwidth']['copy_GBps']:.1f} GB/s copy)")
    ax.legend(fontsize=8)
    return _save(fig, out / "scaling.png")


def write_all(res: dict, out: Path) -> list[str]:
    out.mkdir(parents=True, exist_ok=True)
    names = []
    for fn in (plot_passes, plot_lights, plot_triangles, plot_memory, plot_speed_error,
               plot_opencv, plot_scaling):
        n = fn(res, out)
        if n:
            names.append(n)
    return names
