"""``pixelview bench stability --texels``: the continuous orbit with the surface texels
(``pixelate.grid`` 'surface', pixelview/chain/texels.py) against the screen grid, and their frame
times against the fast path's (docs/stability.md, "The continuous orbit").

Orbit rows: the camera rows' metric (``stability.run_sequence``: 0.5 degree yaw steps, the
snapped camera, the bounding sphere framed, diffuse lighting) on the bundled scene, both
projections, the schema's chain otherwise; each grid with and without the dither. Frame times:
the bundled scene at 1280x720 (docs/benchmarks.md's size), the fast path
(``lighting.resolution = block``), the paper path (every stage at full resolution) and the
surface texels, in rounds that alternate them (``timing.measure``: warm-up, ``ctx.finish()``
inside the timed region, medians), with the texels' frame per pass.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..params import ChainParams
from ..chain.pipeline import headless_pipeline
from ..chain.request import RenderRequest
from ..scene.default import load_default_scene
from . import stability as st
from .timing import loadavg, measure

#: (label, changes to the camera rows' parameters)
ORBIT_MODES = (
    ("screen grid (today), screen anchor", {}),
    ("screen grid, surface anchor", {"dither": {"anchor": "surface"}}),
    ("screen grid, no dither", {"dither": {"mode": "none"}}),
    ("surface texels", {"pixelate": {"grid": "surface"}}),
    ("surface texels, no dither", {"pixelate": {"grid": "surface"}, "dither": {"mode": "none"}}),
    ("surface texels, no outlines", {"pixelate": {"grid": "surface", "outline": False},
                                     "edge": {"source": "none"}}),
)


def near_border(a: st.FrameData, b: st.FrameData, border: int) -> float:
    """The spurious pixels of B (``stability.spurious_change``) whose colour is found within
    one pixel of where they land in A, as a fraction of B's covered pixels: the changes a
    half-pixel rounding of the reprojection at a colour border explains (the metric compares
    a pixel with the nearest pixel centre, up to half a pixel from the surface point)."""
    H, W = b.depth.shape
    cov = (b.depth > 0) & st._inner(H, W, border)
    xa, ya, za = st.project(st.world_points(b.depth, b.camera), a.camera, (W, H))
    ix, iy = np.floor(xa + 0.5), np.floor(ya + 0.5)
    inside = cov & np.isfinite(ix) & np.isfinite(iy) & (ix >= 1) & (ix < W - 1) & \
        (iy >= 1) & (iy < H - 1)
    ixc = np.clip(np.nan_to_num(ix), 1, W - 2).astype(np.int64)
    iyc = np.clip(np.nan_to_num(iy), 1, H - 2).astype(np.int64)
    da = a.depth[iyc, ixc]
    tracked = inside & (da > 0) & (a.ids[iyc, ixc] == b.ids) & \
        (np.abs(da - za) <= st.DEPTH_TOLERANCE * np.maximum(za, 1e-30))
    spur = tracked & np.any(b.image != a.image[iyc, ixc], axis=-1)
    near = np.zeros_like(spur)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            near |= np.all(b.image == a.image[iyc + dy, ixc + dx], axis=-1)
    n = int(np.count_nonzero(cov))
    return float(np.count_nonzero(spur & near)) / n if n else 0.0


def orbit_rows(size=(480, 300), frames=9, progress=None) -> list:
    """Spurious change per 0.5 degree orbit step of every ORBIT_MODES row, both projections,
    and the part of it within one pixel (``near_border``)."""
    rows = []
    base = ChainParams().set("camera", distance=st.DISTANCE)
    with headless_pipeline(load_default_scene()) as pipe:
        for proj in ("orthographic", "perspective"):
            for label, changes in ORBIT_MODES:
                p = st.bench_params(size, proj, True, "screen", base).apply(changes)
                frac, naive, ch, kept = st.run_sequence(pipe, p, "orbit", frames, keep=True)
                border = st.BORDER_BLOCKS * p.pixelate.pixel_size
                near = float(np.mean([near_border(x, y, border)
                                      for x, y in zip(kept, kept[1:])]))
                rows.append(dict(projection=proj, mode=label, spurious=frac, near=near,
                                 worst=max(c.fraction for c in ch), naive=naive))
                if progress:
                    progress(rows[-1])
    return rows


FRAME_MODES = (
    ("fast path", {"lighting": {"resolution": "block"}}),
    ("paper path", {}),
    ("surface texels", {"pixelate": {"grid": "surface"}}),
)


def frame_times(size=(1280, 720), rounds=4, frames=5) -> dict:
    """Median wall ms of every FRAME_MODES chain, alternating in ``rounds``; the texels' frame
    per pass (a frame with a finish after every pass)."""
    base = ChainParams().set("output", size=tuple(size))
    walls = {label: [] for label, _ in FRAME_MODES}
    load0 = loadavg()
    with headless_pipeline(load_default_scene()) as pipe:
        finish = pipe.gpu.ctx.finish
        for _ in range(rounds):
            for label, changes in FRAME_MODES:
                p = base.apply(changes)
                walls[label] += measure(lambda: pipe.render(p), finish, 1, frames).wall
        passes = pipe.render(base.apply(dict(FRAME_MODES)["surface texels"]),
                             RenderRequest(timing=True)).timings
    med = {k: float(np.median(v)) for k, v in walls.items()}
    return dict(size=tuple(size), median_ms=med, frames=sum(len(v) for v in walls.values()),
                ratio=med["surface texels"] / med["fast path"],
                ratio_paper=med["surface texels"] / med["paper path"],
                passes={k: round(float(v), 2) for k, v in passes.items()},
                load_before=load0, load_after=loadavg())


def format_report(rows: list, times: dict, seconds: float) -> str:
    out = ["| projection | mode | spurious (mean) | of it within one pixel | "
           "spurious (worst step) | naive change |",
           "|---|---|---:|---:|---:|---:|"]
    for r in rows:
        out.append(f"| {r['projection']} | {r['mode']} | {100 * r['spurious']:.3f} % | "
                   f"{100 * r['near']:.3f} % | {100 * r['worst']:.3f} % | "
                   f"{100 * r['naive']:.2f} % |")
    w, h = times["size"]
    out += ["", f"| chain ({w}x{h}, bundled scene) | frame (median) | / fast path |",
            "|---|---:|---:|"]
    fast = times["median_ms"]["fast path"]
    for label, ms in times["median_ms"].items():
        out.append(f"| {label} | {ms:.1f} ms | {ms / fast:.2f}x |")
    out += ["", "surface texels per pass (ms, a finish after each): " +
            ", ".join(f"{k} {v}" for k, v in times["passes"].items()),
            f"", f"({times['frames']} timed frames; load {times['load_before']:.2f} before, "
            f"{times['load_after']:.2f} after; {seconds:.0f} s in all)"]
    return "\n".join(out)


def write_image(path, size=(480, 300)) -> None:
    """The screen grid (top) and the surface texels (bottom), orthographic (left) and
    perspective (right), the orbit rows' first frame, as one PNG."""
    from PIL import Image    # optional: Pillow writes the picture only
    base = ChainParams().set("camera", distance=st.DISTANCE)
    w, h = size
    out = Image.new("RGB", (2 * w, 2 * h))
    with headless_pipeline(load_default_scene()) as pipe:
        for row, grid in enumerate(("screen", "surface")):
            for col, proj in enumerate(("orthographic", "perspective")):
                p = st.bench_params(size, proj, True, "screen", base).set("pixelate", grid=grid)
                img = pipe.render(p, st.SPHERE).final_rgba8()[..., :3]
                out.paste(Image.fromarray(np.ascontiguousarray(img)), (col * w, row * h))
    out.save(path)


def command(args) -> int:
    """``pixelview bench stability --texels``: both tables on stdout."""
    t0 = time.perf_counter()
    rows = orbit_rows(progress=lambda r: print(
        f"  {r['projection']:12s} {r['mode']:36s} {100 * r['spurious']:7.3f} %",
        file=sys.stderr, flush=True))
    times = frame_times()
    print(format_report(rows, times, time.perf_counter() - t0))
    if getattr(args, "images", None):
        write_image(f"{args.images}/stability_texels.png")
    return 0
