"""Bytes a frame moves, for the bandwidth floor of the chain.

Counted as compulsory traffic: every texture a fullscreen pass samples is read once and every
target it draws is written once (neighbourhood windows hit the cache, so a 3x3 window still reads
each texel from memory about once). The G-buffer pass writes its attachments twice (clear and
draw), the lighting pass reads its inputs on the covered pixels only (it is depth-tested), the
compute hysteresis touches its buffers once per candidate and pass. This is a lower bound of the
memory traffic: time / (bytes / bandwidth) says how far from memory-bound a pass is."""

from __future__ import annotations

from contextlib import contextmanager

from ..chain.steps import EdgeStep, Hysteresis, Resolution

_BYTES = {"f1": 1, "u1": 1, "i1": 1, "f2": 2, "u2": 2, "i2": 2, "f4": 4, "u4": 4, "i4": 4}


def texture_bytes(tex) -> int:
    return int(tex.width * tex.height * tex.components * _BYTES.get(tex.dtype, 4))


@contextmanager
def record(gpu):
    """Collects ``(fragment, bytes read, bytes written)`` for every fullscreen draw on ``gpu``
    inside."""
    log: list = []

    def observer(fs, fbo, textures):
        read = sum(texture_bytes(t) for t in textures.values())
        written = sum(texture_bytes(t) for t in fbo.color_attachments)
        log.append((fs.fragment, read, written))

    with gpu.observe(observer):
        yield log


PASS_OF_SHADER = {
    "lighting.frag": "lighting", "blur.frag": "blur", "sobel.frag": "sobel", "nms.frag": "nms",
    "hysteresis_seed.frag": "hysteresis", "hysteresis_grow.frag": "hysteresis",
    "subpixel.frag": "subpixel", "pixelate.frag": "pixelate", "outline.frag": "outline",
    "dither.frag": "dither", "composite.frag": "final", "upscale.frag": "final",
    "gray.frag": "gray", "geometry_edges.frag": "geometry_edges", "edge_union.frag": "outline",
}


def frame_traffic(pipe, params, coverage: float) -> dict:
    """Render one frame of ``params`` with ``pipe`` and return bytes per pass (read + written)."""
    with record(pipe.gpu) as log:
        frame = pipe.render(params)
        pipe.gpu.finish()
    per: dict = {}
    for frag, rd, wr in log:
        name = PASS_OF_SHADER.get(frag, frag)
        if frag == "lighting.frag":
            rd = int(rd * coverage)   # only covered pixels fetch their G-buffer texels
        per[name] = per.get(name, 0) + rd + wr
    g = pipe.gbuffer
    atts = [g.albedo, g.normal_depth, g.ids]
    gb = sum(texture_bytes(t) for t in atts) + g.albedo.width * g.albedo.height * 4  # + depth
    scene_bytes = pipe.gpu.tracker.by_owner().get("scene", 0)
    per["gbuffer"] = int(gb * (1.0 + coverage)) + scene_bytes
    hy = pipe.edges.hysteresis
    step = frame.plan.step(EdgeStep)
    if step.canny and step.hysteresis == Hysteresis.LIST and step.resolution == Resolution.FULL:
        n_cand, n_edge = hy.candidates.read_counts()
        w, h = frame.size
        # slot + strong buffers cleared (8 B/px); per candidate: cand, slot x 4, labels and
        # strong flags over merge, resolve and output (about 40 B)
        per["hysteresis"] = per.get("hysteresis", 0) + 8 * w * h + 40 * n_cand
    return {"bytes_per_pass": per, "bytes_total": int(sum(per.values()))}
