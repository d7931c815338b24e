"""Levels of detail against the full mesh (issue 13): for each dense test model on the paper and
the fast path, the frame with ``lod`` off and on at a few error bounds, the triangles drawn,
and the error of the final image against the full mesh's (PSNR, outline blocks within one
block: precision / recall), beside the ~1k-triangle sphere (the goals are ratios to it). A
row's settings and the sphere alternate in batches, so a burst of load from another process
falls on all of them."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from scipy import ndimage

from ..params import LodParams
from ..chain.pipeline import Pipeline
from ..chain.request import RenderRequest
from . import cases as C, scenes
from .accuracy import image_errors
from .timing import loadavg, measure

#: the models of the LOD rows (the dense ones of the triangle table)
LOD_MODELS = ("igea.ply", "SheenCloth.glb", "bunny.ply")
#: error bounds (blocks) of the rows; the default (params.LodParams.error) among them
LOD_ERRORS = (0.25, 0.5, 1.0)


def _outline(frame) -> np.ndarray:
    return (frame.read("outline") > 0.5).copy() if "outline" in frame.stages else None


def outline_near(got: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    """Precision / recall of outline blocks within one block (3 x 3) of the other's."""
    near = np.ones((3, 3), bool)
    p = float((got & ndimage.binary_dilation(ref, near)).sum()) / max(1, int(got.sum()))
    r = float((ref & ndimage.binary_dilation(got, near)).sum()) / max(1, int(ref.sum()))
    return round(p, 6), round(r, 6)


def matched_sphere(sphere, scene):
    """The yardstick sphere with the material of ``scene``'s largest item (double-sided,
    texture, with spherical UVs), or None when that material costs what the sphere's does
    (single-sided, untextured). On llvmpipe a double-sided mesh sets up and rasterises its back
    faces too and a textured one samples its texture in every fragment block a triangle
    touches: a cost of the material, apart from the triangle count the goals are about."""
    item = max(scene.items, key=lambda i: i.triangle_count)
    m = item.material
    textured = m.texture is not None and item.uvs is not None
    if not (m.double_sided or textured):
        return None
    ball = sphere.items[0]
    v = ball.positions.astype(np.float64)
    r = np.linalg.norm(v, axis=1)
    uv = np.stack([np.arctan2(v[:, 2], v[:, 0]) / (2 * np.pi) + 0.5,
                   np.arccos(np.clip(v[:, 1] / np.maximum(r, 1e-12), -1, 1)) / np.pi], axis=1)
    twin = dataclasses.replace(ball, material=m, uvs=uv.astype(np.float32) if textured else None)
    return dataclasses.replace(sphere, items=[twin])


def _timed(b, pipe, params) -> dict:
    cs = b.cases
    st = measure(lambda: pipe.render(params), b.gpu.finish, cs.warmup, cs.frames)
    return st.to_dict()


def paired(b, runs: list, pairs: int) -> list:
    """Frame by frame in turn: ``runs`` = [(pipeline, params), ...], each rendered once (and
    finished) per round, ``pairs`` rounds after a warm-up round; the median over the rounds of
    each run's frame over the first's. A burst of load from another process that lasts longer
    than a round falls on every run of it, so these ratios are steadier than ratios of batch
    medians taken seconds apart (two runs of the same rows on this shared machine read igea's
    0.5-block frame at 0.98x and 1.59x the sphere by batches)."""
    walls = [[] for _ in runs]
    for r in range(pairs + 1):
        for k, (pipe, params) in enumerate(runs):
            t0 = time.perf_counter()
            pipe.render(params)
            b.gpu.finish()
            if r:
                walls[k].append(time.perf_counter() - t0)
    first = np.asarray(walls[0])
    return [round(float(np.median(first / np.asarray(w))), 4) for w in walls[1:]]


def lod_rows(b) -> dict:
    cs = b.cases
    size, P = cs.main_size, cs.main_P
    models = [("generated sphere", scenes.sphere_scene(1010))]
    models += scenes.model_scenes(LOD_MODELS) if not cs.quick else \
        scenes.model_scenes(("bunny.ply",))
    errors = LOD_ERRORS if not cs.quick else (0.5,)
    rows = []
    sphere = models[0][1]
    default = LodParams().error
    for name, scene in models:
        for path, fn in C.PATHS.items():
            base = fn(C.base_params(size, P))
            settings = [("off", None)] + ([] if name == "generated sphere" else
                                          [("on", e) for e in errors])
            # a pipeline per setting: a level is picked with hysteresis, so one pipeline
            # stepping through the bounds would keep the level of the bound before (igea: 0.5
            # blocks drew the 0.25 level); each setting's pick is a fresh one, as a viewer
            # opening the model at that zoom makes (the levels are built once, cached)
            pipes = [Pipeline(b.gpu) for _ in settings]
            yard = Pipeline(b.gpu)      # the ~1k-triangle sphere, timed in the same batches
            twin = matched_sphere(sphere, scene)
            yard2 = Pipeline(b.gpu) if twin is not None else None    # ... with this material
            try:
                for pipe in pipes:
                    pipe.set_scene(scene)
                yard.set_scene(sphere)
                if yard2 is not None:
                    yard2.set_scene(twin)
                full = pipes[0].render(base.set("lod", mode="off"), RenderRequest())
                ref8, ref_out = full.final_rgba8()[..., :3].copy(), _outline(full)
                row = {"model": name, "path": path, "size": list(size), "P": P,
                       "triangles": scene.triangle_count, "load_before": loadavg(),
                       "settings": []}
                for pipe, (mode, err) in zip(pipes, settings):
                    p = base.set("lod", mode=mode) if err is None else \
                        base.set("lod", mode=mode, error=err)
                    f = pipe.render(p)          # waits for the levels (RenderRequest default)
                    s = {"lod": mode, "error_blocks": err, "drawn": f.triangles_drawn,
                         "params": p, "pipe": pipe}
                    got8 = f.final_rgba8()[..., :3]
                    s["errors"] = image_errors(got8, ref8)
                    out = _outline(f)
                    if out is not None and ref_out is not None:
                        pr = outline_near(out, ref_out)
                        s["outline_near_precision"], s["outline_near_recall"] = pr
                    row["settings"].append(s)
                for _ in range(max(1, cs.batches)):          # alternating batches, best kept
                    for s in row["settings"]:
                        t = _timed(b, s["pipe"], s["params"])
                        if "total" not in s or t["median_ms"] < s["total"]["median_ms"]:
                            s["total"] = t
                    t = _timed(b, yard, base.set("lod", mode="off"))
                    if "sphere_total" not in row or \
                            t["median_ms"] < row["sphere_total"]["median_ms"]:
                        row["sphere_total"] = t
                    if yard2 is not None:
                        t = _timed(b, yard2, base.set("lod", mode="off"))
                        if "matched_total" not in row or \
                                t["median_ms"] < row["matched_total"]["median_ms"]:
                            row["matched_total"] = t
                row["sphere_triangles"] = sphere.triangle_count
                # the goals' setting against the yardsticks, frame by frame in turn
                goal = next((s for s in row["settings"] if s["error_blocks"] == default), None)
                if goal is not None:
                    yp = base.set("lod", mode="off")
                    runs = [(goal["pipe"], goal["params"]), (yard, yp)] + \
                        ([(yard2, yp)] if yard2 is not None else [])
                    ratios = paired(b, runs, 2 * cs.frames)
                    goal["paired_vs_sphere"] = ratios[0]
                    if yard2 is not None:
                        goal["paired_vs_matched"] = ratios[1]
                for s in row["settings"]:
                    del s["params"], s["pipe"]
                row["load_after"] = loadavg()
            finally:
                for pipe in pipes:
                    pipe.release()
                yard.release()
                if yard2 is not None:
                    yard2.release()
            for s in row["settings"]:
                b.say(f"lod {name} {path} {s['lod']} {s['error_blocks']}: "
                      f"{s['total']['median_ms']:.2f} ms, {s['drawn']} triangles, "
                      f"PSNR {s['errors']['psnr_db']}, outline P/R "
                      f"{s.get('outline_near_precision')} / {s.get('outline_near_recall')}")
            rows.append(row)
    return {"size": list(size), "P": P, "errors": list(errors), "rows": rows}


#: issue 13's goals (ratios within one run)
NEEDS_GOALS = {"lod_fast_ratio": 1.2, "lod_paper_ratio": 1.1, "lod_outline": 0.98,
               "viewer_speedup": 1.3}
GOAL_MODELS = ("igea.ply", "SheenCloth.glb")


def needs_goals(res: dict) -> list:
    """Issue 13's goals: the dense models with LOD at the default bound against the ~1k-triangle
    sphere of the same run, their outlines against the full mesh, the viewer's new present
    path against the old one."""
    G = NEEDS_GOALS
    goals = []
    lod = res.get("lod") or {}
    rows = lod.get("rows", [])
    default = LodParams().error

    def setting(row, err):
        return next((s for s in row["settings"] if s["error_blocks"] == err), None)

    for path, key in (("fast", "lod_fast_ratio"), ("paper", "lod_paper_ratio")):
        for r in rows:
            if r["model"] not in GOAL_MODELS or r["path"] != path or "sphere_total" not in r:
                continue
            s = setting(r, default)
            if s is None:
                continue
            base = r["sphere_total"]["median_ms"]     # timed in the same batches as the row
            # frame by frame in turn with the sphere where measured, else the batch medians
            paired_ = "paired_vs_sphere" in s
            how = "frames in turn" if paired_ else "batch medians"
            goals.append(C.goal(f"{r['model']} with LOD ({default:g} blocks) <= {G[key]:g}x the "
                               f"{r['sphere_triangles']}-triangle sphere ({path} path; {how})",
                               s["paired_vs_sphere"] if paired_ else
                               s["total"]["median_ms"] / base, G[key], "x"))
            twin = r.get("matched_total")        # beside it: the sphere with the model's material
            if twin is not None:
                goals.append(C.goal(f"{r['model']} with LOD ({default:g} blocks) <= {G[key]:g}x "
                                   f"that sphere with {r['model']}'s material ({path} path, "
                                   f"{how}; not the issue's yardstick)",
                                   s.get("paired_vs_matched",
                                         s["total"]["median_ms"] / twin["median_ms"]),
                                   G[key], "x"))
            for what in ("precision", "recall"):
                v = s.get(f"outline_near_{what}")
                if v is not None:
                    goals.append(C.goal(f"{r['model']} LOD outline {what} within one block "
                                       f">= {G['lod_outline']:.0%} of the full mesh's ({path})",
                                       v, G["lod_outline"], "share", at_most=False))
    view = res.get("viewer") or []
    new = next((r for r in view if r.get("present") == "blocks" and "fast" in r["label"]), None)
    old = next((r for r in view if r.get("present") == "gpu" and "fast" in r["label"]), None)
    if new and old:
        goals.append(C.goal(f"viewer FPS (fast path) >= {G['viewer_speedup']:g}x the old present "
                           "path's (same run)", new["fps"] / old["fps"], G["viewer_speedup"],
                           "x", at_most=False))
    return goals
