"""The benchmark's quality sections: every speed knob's time against its error to the float64
truth (``section_accuracy``, with the OpenGL 3.3 path), and our GPU post chain against an
OpenCV CPU chain and the numpy reference on the same frames (``section_opencv``)."""

from __future__ import annotations

import numpy as np

from ..color import to_codes
from ..gpu.context import GPU
from ..params import ChainParams
from ..chain.pipeline import Pipeline
from ..reference.chain import post_chain
from . import accuracy, cases as C
from .opencv_chain import OpenCVChain
from .timing import KEEP_ALL, TIMED, measure, merge_best, per_pass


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
