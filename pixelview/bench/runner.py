"""The benchmark's sections. Each returns plain data (dicts and lists) for the JSON file, the
report and the plots; none writes anything.

Every timed row gets a fresh ``Pipeline`` (so the GPU bytes counted are that row's, not left over
from a larger earlier row), warm-up frames, then timed frames with ``ctx.finish()`` inside the
timed region (``timing.measure``); per-pass times come from separate frames rendered with
per-pass ``ctx.finish()`` (``timing.per_pass``)."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..gpu.context import GPU
from ..params import ChainParams
from ..chain.pipeline import Pipeline
from . import cases as C, scenes, traffic
from .animation_rows import animation_rows
from .art import art_rows
from .lod_rows import lod_rows, needs_goals
from .machine import memory_bandwidth
from .present import present_rows
from .quality import section_accuracy, section_opencv  # noqa: F401 - run_all's sections
from .sprites import sprite_rows
from .timing import TIMED, loadavg, measure, merge_best, per_pass
from .unused import unused_rows
from .viewer import viewer_rows



def _rss() -> int | None:
    try:
        import psutil  # heavy: psutil
        return int(psutil.Process().memory_info().rss)
    except Exception:  # noqa: BLE001 - psutil is optional
        return None


@dataclass
class Bench:
    gpu: GPU
    cases: C.Cases
    log: object = None
    scene: object = None
    _coverage: dict = field(default_factory=dict)

    def say(self, msg: str) -> None:
        if self.log is not None:
            print(f"[bench {time.strftime('%H:%M:%S')} load {loadavg():.2f}] {msg}",
                  file=self.log, flush=True)

    def default_scene(self):
        if self.scene is None:
            self.scene = scenes.default_scene()
        return self.scene

    # -- rows -------------------------------------------------------------------------------
    def row(self, scene, params: ChainParams, label: str, passes: bool = True,
            prev: dict | None = None) -> dict:
        """Time ``params`` on ``scene`` with a fresh pipeline: frame statistics, per-pass
        medians, coverage, memory. With ``prev`` (the same row from an earlier sweep) the
        batch with the lower median is kept, and for each pass the lower median."""
        cs = self.cases
        pipe = Pipeline(self.gpu)
        try:
            pipe.set_scene(scene)
            first = pipe.render(params)
            coverage = float(np.mean(first.read("depth") > 0))
            st = measure(lambda: pipe.render(params), self.gpu.finish,
                         cs.warmup, cs.frames)
            pp = per_pass(lambda: pipe.render(params, TIMED), cs.pass_frames) \
                if passes else {}
            out = {"label": label, "size": list(params.output.size),
                   "P": params.pixelate.pixel_size, "lights": params.lighting.lights,
                   "triangles": scene.triangle_count, "coverage": round(coverage, 4),
                   "total": st.to_dict(), "passes": pp,
                   "rss_bytes": _rss(), "gpu_bytes": self.gpu.tracker.bytes,
                   "gpu_bytes_by_owner": self.gpu.tracker.by_owner()}
        finally:
            pipe.release()
        if prev is not None:
            out = merge_best(prev, out)
        self.say(f"{label}: {out['total']['median_ms']:.2f} ms (IQR {out['total']['iqr_ms']:.2f})")
        return out

    def rows(self, jobs: list) -> list:
        """Rows for ``jobs`` = [(scene, params, label, extra fields)], measured in
        ``cases.batches`` sweeps over all of them: a row's batches lie minutes apart, so a burst
        of load from another process spoils at most one of them; the best is kept."""
        out = []
        for scene, params, label, extra in jobs:
            r = self.row(scene, params, label)
            r.update(extra)
            out.append(r)
        for _ in range(1, self.cases.batches):
            for i, (scene, params, label, extra) in enumerate(jobs):
                out[i] = self.row(scene, params, label, prev=out[i])
        return out


# -- sections -------------------------------------------------------------------------------

def section_passes(b: Bench) -> list:
    """Per pass and total at each resolution and PixelSize, paper and fast path; and a close-up
    of the main size (most of the frame covered: lighting cost follows coverage)."""
    cs, scene = b.cases, b.default_scene()
    jobs = []
    for size in cs.resolutions:
        for P in cs.pixel_sizes:
            for path, f in C.PATHS.items():
                if path == "fast" and P == 1:
                    continue   # at PixelSize 1 the block grid is the screen: the paper path
                jobs.append((scene, f(C.base_params(size, P)),
                             f"{path} {size[0]}x{size[1]} P{P}", {"path": path}))
    for path, f in C.PATHS.items():
        p = f(C.base_params(cs.main_size, cs.main_P)).set("camera", distance=cs.close_up)
        jobs.append((scene, p, f"{path} close-up {cs.main_size[0]}x{cs.main_size[1]}",
                     {"path": path, "close_up": True}))
    return b.rows(jobs)


def section_lights(b: Bench) -> list:
    cs, scene = b.cases, b.default_scene()
    jobs = []
    for n in cs.lights:
        for path, f in C.PATHS.items():
            paper = C.PAPER_TABLE2.get(n, (None, None))
            jobs.append((scene, f(C.base_params(cs.main_size, cs.main_P, lights=n)),
                         f"{path} {n} lights",
                         {"path": path, "paper_cpu_ms": paper[0], "paper_gpu_ms": paper[1]}))
    return b.rows(jobs)


def section_triangles(b: Bench) -> list:
    cs = b.cases
    items = [("generated sphere", scenes.sphere_scene(t)) for t in cs.triangles]
    if cs.models:
        items += [(name, s) for name, s in scenes.model_scenes()]
    jobs = []
    for name, scene in items:
        bn = C.bin_of(scene.triangle_count)
        paper = C.PAPER_TABLE1.get(bn) if bn else None
        paper = paper if paper else (None, None, None)
        for path, f in C.PATHS.items():
            jobs.append((scene, f(C.base_params(cs.main_size, cs.main_P)),
                         f"{path} {name} ({scene.triangle_count} tris)",
                         {"path": path, "model": name, "bin": list(bn) if bn else None,
                          "paper_scenes": paper[0], "paper_cpu_ms": paper[1],
                          "paper_gpu_ms": paper[2]}))
    return b.rows(jobs)


def _fit(x, y) -> dict | None:
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 2 or np.ptp(x) == 0:
        return None
    A = np.stack([np.ones_like(x), x], axis=1)
    (a, s), *_ = np.linalg.lstsq(A, y, rcond=None)
    pred = a + s * x
    ss = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum((y - pred) ** 2)) / ss if ss > 0 else 1.0
    return {"intercept": float(a), "slope": float(s), "r2": round(r2, 4)}


def section_scaling(b: Bench, res: dict) -> dict:
    """Fitted cost per pixel, per light and per triangle, and the bandwidth floor (the frame's
    compulsory bytes over the measured memory bandwidth) beside the measured time."""
    cs = b.cases
    out: dict = {"bandwidth": memory_bandwidth(64 if cs.quick else 256)}
    bw = out["bandwidth"]["copy_GBps"] * 1e9
    fits: dict = {}
    for path in C.PATHS:
        rows = [r for r in res.get("passes", []) if r["path"] == path and r["P"] == cs.main_P
                and not r.get("close_up")]
        f = _fit([r["size"][0] * r["size"][1] / 1e6 for r in rows],
                 [r["total"]["median_ms"] for r in rows])
        if f:
            fits[f"{path}_ms_per_megapixel"] = f
        rows = [r for r in res.get("lights", []) if r["path"] == path]
        f = _fit([r["lights"] for r in rows], [r["total"]["median_ms"] for r in rows])
        if f:
            fits[f"{path}_ms_per_light"] = f
        rows = [r for r in res.get("triangles", []) if r["path"] == path
                and r["model"] == "generated sphere"]
        f = _fit([r["triangles"] / 1e3 for r in rows], [r["total"]["median_ms"] for r in rows])
        if f:
            fits[f"{path}_ms_per_1k_triangles"] = f
    out["fits"] = fits
    mem: dict = {}   # the paper's claim: memory grows linearly with triangles and lights
    for path in C.PATHS:
        for key, rows, x in (
                ("per_pixel", [r for r in res.get("passes", []) if r["path"] == path
                               and r["P"] == cs.main_P and not r.get("close_up")],
                 lambda r: r["size"][0] * r["size"][1]),
                ("per_light", [r for r in res.get("lights", []) if r["path"] == path],
                 lambda r: r["lights"]),
                ("per_triangle", [r for r in res.get("triangles", []) if r["path"] == path
                                  and r["model"] == "generated sphere"],
                 lambda r: r["triangles"])):
            for what in ("gpu_bytes", "rss_bytes"):
                if rows and all(r.get(what) for r in rows):
                    f = _fit([x(r) for r in rows], [r[what] for r in rows])
                    if f:
                        mem[f"{path}_{what}_{key}"] = f
    out["memory_fits"] = mem
    floors = []
    scene = b.default_scene()
    for size in cs.resolutions:
        for path, fn in C.PATHS.items():
            p = fn(C.base_params(size, cs.main_P))
            pipe = Pipeline(b.gpu)
            pipe.set_scene(scene)
            first = pipe.render(p)
            cov = float(np.mean(first.read("depth") > 0))
            t = traffic.frame_traffic(pipe, p, cov)
            pipe.release()
            measured = next((r["total"]["median_ms"] for r in res.get("passes", [])
                             if r["path"] == path and r["P"] == cs.main_P
                             and r["size"] == list(size) and not r.get("close_up")), None)
            floors.append({"size": list(size), "path": path, "P": cs.main_P,
                           "bytes": t["bytes_total"], "bytes_per_pass": t["bytes_per_pass"],
                           "floor_ms": round(t["bytes_total"] / bw * 1e3, 4),
                           "measured_ms": measured})
    out["floors"] = floors
    return out


def section_goals(res: dict, cases: C.Cases) -> list:
    """Issue 4's goals, each with the measured value, met or not, and by how much."""
    G = C.GOALS
    W, H = cases.main_size
    goals = []

    def find(rows, **kw):
        for r in rows:
            if all(r.get(k) == v for k, v in kw.items()):
                return r
        return None

    passes = [r for r in res.get("passes", []) if not r.get("close_up")]
    for path in C.PATHS:
        r = find(passes, path=path, size=[W, H], P=cases.main_P, lights=1)
        if r:
            goals.append(C.goal(f"full chain <= {G['frame_ms']:g} ms, 1 light ({path} path)",
                               r["total"]["median_ms"], G["frame_ms"], "ms"))
    lights = res.get("lights", [])
    for path in C.PATHS:
        a, z = find(lights, path=path, lights=1), find(lights, path=path, lights=100)
        if a and z:
            goals.append(C.goal(f"100 lights <= {G['lights_ratio']:g}x the 1-light frame "
                               f"({path} path)",
                               z["total"]["median_ms"] / a["total"]["median_ms"],
                               G["lights_ratio"], "x"))
    tris = [r for r in res.get("triangles", []) if r["model"] == "generated sphere"]
    for path in C.PATHS:
        rows = sorted([r for r in tris if r["path"] == path], key=lambda r: r["triangles"])
        small = [r for r in rows if r["triangles"] <= 5000]
        big = [r for r in rows if r["triangles"] >= 100000]
        if small and big:
            a = min(small, key=lambda r: abs(np.log(r["triangles"] / 1000)))
            z = big[-1]
            goals.append(C.goal(f"{z['triangles'] / 1000:.0f}k triangles <= "
                               f"{G['triangles_ratio']:g}x the {a['triangles']}-triangle frame "
                               f"({path} path)",
                               z["total"]["median_ms"] / a["total"]["median_ms"],
                               G["triangles_ratio"], "x"))
    cv = res.get("opencv")
    if cv:
        goals.append(C.goal(f"GPU post chain >= {G['opencv_speedup']:g}x as fast as OpenCV "
                           "(same frames)", cv["ratios"]["opencv_over_gpu"],
                           G["opencv_speedup"], "x", at_most=False))
    acc = res.get("accuracy")
    if acc:
        r = next((r for r in acc["rows"] if r["knob"] == "exact (paper path)"), None)
        if r and r["passes"]:
            share = r["passes"].get("hysteresis", 0.0) / max(1e-9, sum(r["passes"].values()))
            goals.append(C.goal(f"exact hysteresis <= {G['hysteresis_share']:.0%} of the chain "
                               "(paper path)", share, G["hysteresis_share"], "share"))
    return goals


SECTIONS = ("passes", "lights", "triangles", "accuracy", "opencv", "scaling", "viewer",
            "present", "unused", "sprites", "lod", "animation", "art")


def section_animation(b: Bench) -> dict:
    return animation_rows(b)


def section_lod(b: Bench) -> dict:

    return lod_rows(b)


def section_sprites(b: Bench) -> dict:
    return sprite_rows(b)


def section_art(b: Bench) -> dict:
    return art_rows(b, quick=b.cases.quick)


def section_present(b: Bench) -> list:
    return present_rows(b)


def section_unused(b: Bench) -> list:
    return unused_rows(b)


def section_viewer(b: Bench) -> list:
    cs = b.cases
    rows = viewer_rows(b.gpu, warmup=cs.warmup, frames=cs.frames, batches=cs.batches)
    for r in rows:
        b.say(f"viewer, {r['label']}: {r['fps']:.1f} FPS")
    return rows


def run_all(b: Bench, only=None) -> dict:
    res: dict = {}
    for name in SECTIONS:
        if only and name not in only:
            continue
        t = time.perf_counter()
        b.say(f"section {name}")
        if name == "scaling":
            res[name] = section_scaling(b, res)
        else:
            res[name] = globals()[f"section_{name}"](b)
        res.setdefault("section_seconds", {})[name] = round(time.perf_counter() - t, 2)

    res["goals"] = section_goals(res, b.cases) + needs_goals(res)
    return res


def main_log():
    return sys.stderr
