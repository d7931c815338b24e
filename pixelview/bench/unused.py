"""Only used work (issue 13): the paper path's frame with ``RenderRequest.skip_unused`` on (the
default: blur, Sobel and NMS on the tile spans near covered pixels) and off (every pixel), the
two alternating in batches, each keeping its best; per-pass times of both; and whether every
stage of the frame has the same bytes either way (docs/performance.md, "Only used work")."""

from __future__ import annotations

from ..chain.pipeline import Pipeline
from ..chain.request import RenderRequest
from . import cases as C
from .timing import loadavg, measure, per_pass

#: the per-pass times the report shows (the masked stages and the mask's passes)
PASSES = ("coverage", "blur", "sobel", "nms")


def _stages(frame) -> dict:
    return {n: frame.read(n).tobytes() for n in frame.stages}


def unused_rows(b) -> list:
    cs, scene = b.cases, b.default_scene()
    params = C.paper_path(C.base_params(cs.main_size, cs.main_P))
    pipe = Pipeline(b.gpu)
    try:
        pipe.set_scene(scene)
        row = {"path": "paper", "size": list(cs.main_size), "P": cs.main_P,
               "load_before": loadavg()}
        same = _stages(pipe.render(params, RenderRequest.everything(skip_unused=True))) == \
            _stages(pipe.render(params, RenderRequest.everything(skip_unused=False)))
        for _ in range(max(1, cs.batches)):
            for key, skip in (("on", True), ("off", False)):
                req = RenderRequest(skip_unused=skip)
                st = measure(lambda: pipe.render(params, req), b.gpu.finish, cs.warmup,
                             cs.frames)
                if key not in row or st.median < row[key]["median_ms"]:
                    row[key] = st.to_dict()
        for key, skip in (("on", True), ("off", False)):
            row[f"passes_{key}"] = per_pass(
                lambda: pipe.render(params, RenderRequest(timing=True, skip_unused=skip)),
                cs.pass_frames)
        row["identical"] = bool(same)
        row["ratio"] = round(row["on"]["median_ms"] / row["off"]["median_ms"], 3)
        row["load_after"] = loadavg()
    finally:
        pipe.release()
    b.say(f"only used work, paper path: {row['on']['median_ms']:.2f} ms against "
          f"{row['off']['median_ms']:.2f} ms every pixel ({row['ratio']:.2f}x), identical "
          f"{row['identical']}")
    return [row]
