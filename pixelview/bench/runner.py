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

from ..color import to_codes
from ..gpu.context import GPU
from ..params import ChainParams
from ..pipeline import Pipeline
from ..request import RenderRequest
from . import accuracy, cases as C, scenes, traffic
from .timing import loadavg, measure, per_pass

TIMED = RenderRequest(timing=True)
KEEP_ALL = RenderRequest.everything()


def _rss() -> int | None:
    try:
        import psutil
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


def merge_best(prev: dict, new: dict) -> dict:
    """``prev`` with the better timing of the two (lower median), per pass the lower median,
    and every batch's median in ``total.batch_medians_ms``."""
    meds = prev["total"].get("batch_medians_ms", [prev["total"]["median_ms"]]) + \
        [new["total"]["median_ms"]]
    out = dict(prev)
    if new["total"]["median_ms"] < prev["total"]["median_ms"]:
        out["total"] = new["total"]
    out["total"] = dict(out["total"], batch_medians_ms=meds)
    out["passes"] = {k: min(v, new["passes"].get(k, v)) for k, v in prev["passes"].items()}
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


def section_accuracy(b: Bench) -> dict:
    """Speed against error for every knob, on the default scene at the accuracy size."""
    cs, scene = b.cases, b.default_scene()
    base = C.base_params(cs.accuracy_size, cs.main_P)
    pipe = Pipeline(b.gpu)
    refs: dict = {}
    rows = []
    try:
        pipe.set_scene(scene)
        truth_frame = None
        for knob in C.KNOBS:
            if knob.name not in cs.knobs:
                continue
            p = knob.apply(base)
            ex = accuracy.exact_params(p)
            key = repr(ex.to_dict())
            if key not in refs:
                f = pipe.render(ex, KEEP_ALL)
                refs[key] = accuracy.reference_frame(f, ex)
                if truth_frame is None:
                    truth_frame = f
            ref = refs[key]
            f = pipe.render(p, KEEP_ALL)
            err = accuracy.frame_errors(f, ref)
            rows.append({"knob": knob.name, "what": knob.what, "changes": knob.changes,
                         "errors": err, "params": p, **_knob_timing(b, pipe, p)})
            b.say(f"knob {knob.name}: {rows[-1]['total']['median_ms']:.2f} ms, "
                  f"PSNR {err['psnr_db']}, edges {err['edge_mismatch']}")
        for _ in range(1, cs.batches):          # later sweeps: the best batch is kept
            for r in rows:
                t = merge_best(r, _knob_timing(b, pipe, r["params"]))
                r["total"], r["passes"] = t["total"], t["passes"]
    finally:
        pipe.release()
    for r in rows:
        del r["params"]
    if cs.gl33:
        rows.append(_gl33_row(b, base, refs[repr(accuracy.exact_params(base).to_dict())]))
    return {"size": list(cs.accuracy_size), "P": cs.main_P, "rows": rows}


def _knob_timing(b: Bench, pipe, p: ChainParams) -> dict:
    cs = b.cases
    st = measure(lambda: pipe.render(p), b.gpu.finish, cs.warmup, cs.frames)
    return {"total": st.to_dict(),
            "passes": per_pass(lambda: pipe.render(p, TIMED), cs.pass_frames)}


def _gl33_row(b: Bench, p: ChainParams, ref: dict) -> dict:
    """The OpenGL 3.3 path (no compute: growth hysteresis until no change, gathers by
    texelFetch, the outline by gather) on its own context."""
    cs = b.cases
    gpu33 = GPU.headless(max_version=330)
    try:
        with gpu33.activate():
            pipe = Pipeline(gpu33)
            pipe.set_scene(b.default_scene())
            f = pipe.render(p, KEEP_ALL)
            err = accuracy.frame_errors(f, ref)
            st = measure(lambda: pipe.render(p), gpu33.finish, cs.warmup,
                         cs.frames)
            pp = per_pass(lambda: pipe.render(p, TIMED), cs.pass_frames)
            growth = pipe.edges.hysteresis.last_passes
            pipe.release()
    finally:
        gpu33.release()
    b.say(f"GL 3.3 path: {st.median:.2f} ms")
    return {"knob": "GL 3.3 path (exact growth)", "what": f"no compute shaders: {growth} "
            "growth passes until no change", "changes": {}, "total": st.to_dict(),
            "passes": pp, "errors": err}


def section_opencv(b: Bench) -> dict:
    """Our GPU post chain, an OpenCV CPU post chain and the numpy float64 reference on the same
    frames (the display images of the default scene from a few camera angles)."""
    from ..reference.chain import post_chain
    from .opencv_chain import OpenCVChain

    cs, scene = b.cases, b.default_scene()
    params = C.base_params(cs.main_size, cs.main_P)
    yaws = [35.0 + 45.0 * i for i in range(cs.opencv_frames)]
    pipe = Pipeline(b.gpu)
    pipe.set_scene(scene)
    frames = []
    for yaw in yaws:
        f = pipe.render(params.set("camera", yaw=yaw))
        c = f.read("color")
        C8 = to_codes(c[..., :3])
        cov = c[..., 3] > 0.5
        rgba = np.concatenate([C8, (cov[..., None] * 255).astype(np.uint8)], axis=2)
        frames.append((C8, cov, rgba))
    cvc = OpenCVChain(params)
    rep = max(1, cs.opencv_repeats)

    def over_frames(fn, finish=lambda: None, repeats=rep, warm=1):
        for C8, cov, rgba in frames[:1]:
            for _ in range(warm):
                fn(C8, cov, rgba)
                finish()
        st_all = []
        for C8, cov, rgba in frames:
            s = measure(lambda: fn(C8, cov, rgba), finish, 0, repeats)
            st_all += s.wall
        return st_all

    gpu_stylize = over_frames(lambda C8, cov, rgba: pipe.stylize(rgba, params), b.gpu.finish)
    gpu_post = []       # the post chain on the frame already on the GPU (no upload)
    for C8, cov, rgba in frames:
        pipe.stylize(rgba, params)
        gpu_post += measure(lambda: pipe.restylize(params), b.gpu.finish, 1, rep).wall
    gpu_render = []
    for yaw in yaws:
        py = params.set("camera", yaw=yaw)
        s = measure(lambda: pipe.render(py), b.gpu.finish, 1, rep)
        gpu_render += s.wall
    cv_ms = over_frames(lambda C8, cov, rgba: cvc.run(C8, cov))
    ref_ms = over_frames(lambda C8, cov, rgba: post_chain(C8 / 255.0, params, coverage=cov),
                         repeats=cs.reference_repeats, warm=0)
    # agreement on each frame: GPU and OpenCV finals against the float64 reference
    agree = []
    for C8, cov, rgba in frames:
        ref = post_chain(C8 / 255.0, params, coverage=cov)
        ref8 = to_codes(ref["final"][..., :3])
        g = pipe.stylize(rgba, params)
        g8 = accuracy.final8(g)
        ge = g.read("edges") > 0.5
        o = cvc.run(C8, cov)
        re_ = ref["edges"]
        agree.append({
            "gpu_vs_reference": accuracy.image_errors(g8, ref8),
            "opencv_vs_reference": accuracy.image_errors(o["final"], ref8),
            "gpu_edge_mismatch": round(float(np.count_nonzero(ge != re_)) / max(1, re_.sum()), 6),
            "opencv_edge_mismatch": round(float(np.count_nonzero(o["edges"] != re_))
                                          / max(1, re_.sum()), 6)})
    pipe.release()

    def stat(v):
        v = np.asarray(v, float)
        q1, q3 = np.percentile(v, [25, 75])
        return {"median_ms": round(float(np.median(v)), 4), "iqr_ms": round(float(q3 - q1), 4),
                "n": int(v.size)}

    out = {"size": list(cs.main_size), "P": cs.main_P, "yaws": yaws,
           "gpu_post_chain": stat(gpu_post), "gpu_stylize_with_upload": stat(gpu_stylize),
           "gpu_full_render": stat(gpu_render), "opencv_post_chain": stat(cv_ms),
           "numpy_reference": stat(ref_ms), "agreement": agree}
    g, o, r = (out[k]["median_ms"] for k in ("gpu_post_chain", "opencv_post_chain",
                                              "numpy_reference"))
    out["ratios"] = {"opencv_over_gpu": round(o / g, 4), "reference_over_gpu": round(r / g, 4),
                     "reference_over_opencv": round(r / o, 4)}
    b.say(f"OpenCV: gpu post {g:.2f} ms, opencv {o:.2f} ms, reference {r:.1f} ms")
    return out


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
    from .machine import memory_bandwidth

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


def _goal(goal: str, value: float, target: float, unit: str, at_most: bool = True) -> dict:
    """One goal: ``off_by`` > 1 means missed by that factor (value / target for an upper bound,
    target / value for a lower bound)."""
    met = value <= target if at_most else value >= target
    off = value / target if at_most else (target / value if value else float("inf"))
    return {"goal": goal, "value": round(float(value), 4), "target": target, "unit": unit,
            "at_most": at_most, "met": bool(met), "off_by": round(float(off), 3)}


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
            goals.append(_goal(f"full chain <= {G['frame_ms']:g} ms, 1 light ({path} path)",
                               r["total"]["median_ms"], G["frame_ms"], "ms"))
    lights = res.get("lights", [])
    for path in C.PATHS:
        a, z = find(lights, path=path, lights=1), find(lights, path=path, lights=100)
        if a and z:
            goals.append(_goal(f"100 lights <= {G['lights_ratio']:g}x the 1-light frame "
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
            goals.append(_goal(f"{z['triangles'] / 1000:.0f}k triangles <= "
                               f"{G['triangles_ratio']:g}x the {a['triangles']}-triangle frame "
                               f"({path} path)",
                               z["total"]["median_ms"] / a["total"]["median_ms"],
                               G["triangles_ratio"], "x"))
    cv = res.get("opencv")
    if cv:
        goals.append(_goal(f"GPU post chain >= {G['opencv_speedup']:g}x as fast as OpenCV "
                           "(same frames)", cv["ratios"]["opencv_over_gpu"],
                           G["opencv_speedup"], "x", at_most=False))
    acc = res.get("accuracy")
    if acc:
        r = next((r for r in acc["rows"] if r["knob"] == "exact (paper path)"), None)
        if r and r["passes"]:
            share = r["passes"].get("hysteresis", 0.0) / max(1e-9, sum(r["passes"].values()))
            goals.append(_goal(f"exact hysteresis <= {G['hysteresis_share']:.0%} of the chain "
                               "(paper path)", share, G["hysteresis_share"], "share"))
    return goals


SECTIONS = ("passes", "lights", "triangles", "accuracy", "opencv", "scaling", "viewer",
            "present", "sprites", "lod", "animation")


def section_animation(b: Bench) -> dict:
    from .animation_rows import animation_rows

    return animation_rows(b)


def section_lod(b: Bench) -> dict:
    from .lod_rows import lod_rows

    return lod_rows(b)


def section_sprites(b: Bench) -> dict:
    from .sprites import sprite_rows

    return sprite_rows(b)


def section_present(b: Bench) -> list:
    from .present import present_rows

    return present_rows(b)


def section_viewer(b: Bench) -> list:
    from .viewer import viewer_rows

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
    from .lod_rows import needs_goals

    res["goals"] = section_goals(res, b.cases) + needs_goals(res)
    return res


def main_log():
    return sys.stderr
