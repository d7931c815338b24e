"""The path to the screen (issue 13): the final image as the chain drew it before (a W x H
upscale pass, then a W x H read-back) against the block image (read back, repeated P x P times
on the CPU), headless, on the paper and the fast path; the same bytes either way (checked).
The viewer's side (one nearest-neighbour draw of the block image into the window) is the
viewer section's old / new rows."""

from __future__ import annotations

import numpy as np

from ..gpu.context import read_texture
from ..chain.pipeline import Pipeline
from ..chain.request import RenderRequest
from . import cases as C
from .timing import loadavg, measure


def _image(pipe: Pipeline, params, present: str):
    """One frame and its 8-bit final image, the way the request's ``present`` makes it."""
    f = pipe.render(params, RenderRequest(present=present))
    if present == "gpu":
        with pipe.gpu.activate():
            return read_texture(f.final).copy()
    return f.final_rgba8()


def present_rows(b) -> list:
    cs, scene = b.cases, b.default_scene()
    rows = []
    for P in sorted({cs.main_P, 8}):
        for path, fn in C.PATHS.items():
            params = fn(C.base_params(cs.main_size, P))
            pipe = Pipeline(b.gpu)
            try:
                pipe.set_scene(scene)
                out = {"path": path, "size": list(cs.main_size), "P": P,
                       "load_before": loadavg()}
                images = {}
                # alternating batches, so that a burst of load hits both ways alike
                for _ in range(max(1, cs.batches)):
                    for present in ("gpu", "blocks"):
                        images[present] = _image(pipe, params, present)
                        st = measure(lambda: _image(pipe, params, present), b.gpu.finish,
                                     cs.warmup, cs.frames)
                        prev = out.get(present)
                        if prev is None or st.median < prev["median_ms"]:
                            out[present] = st.to_dict()
                out["identical"] = bool(np.array_equal(images["gpu"], images["blocks"]))
                out["load_after"] = loadavg()
                out["speedup"] = round(out["gpu"]["median_ms"] / out["blocks"]["median_ms"], 3)
            finally:
                pipe.release()
            b.say(f"present {path} P{P}: upscale pass + read {out['gpu']['median_ms']:.2f} ms, "
                  f"blocks + CPU {out['blocks']['median_ms']:.2f} ms, "
                  f"identical {out['identical']}")
            rows.append(out)
    return rows
