"""Timing rules (kornia's benchmark rules): warm-up frames first, ``ctx.finish()`` inside the timed
region, then the median and the inter-quartile range over enough frames; wall time and the CPU
time of this process (llvmpipe's threads included) side by side, with the load average around
each measurement (other processes on the machine inflate wall time, much less CPU time)."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from ..chain.request import RenderRequest

#: a frame with per-pass times (every pass followed by ctx.finish())
TIMED = RenderRequest(timing=True)
#: a frame keeping every optional stage (the accuracy rows compare them)
KEEP_ALL = RenderRequest.everything()


def loadavg() -> float:
    try:
        return float(os.getloadavg()[0])
    except OSError:  # not on every platform
        return float("nan")


@dataclass
class Stats:
    """Wall and CPU milliseconds of ``n`` frames, with the 1-minute load average before and
    after."""

    wall: list = field(default_factory=list)
    cpu: list = field(default_factory=list)
    load_before: float = float("nan")
    load_after: float = float("nan")
    batch_medians: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.wall)

    @property
    def median(self) -> float:
        return float(np.median(self.wall)) if self.wall else float("nan")

    @property
    def iqr(self) -> float:
        if not self.wall:
            return float("nan")
        q1, q3 = np.percentile(self.wall, [25, 75])
        return float(q3 - q1)

    @property
    def cpu_median(self) -> float:
        return float(np.median(self.cpu)) if self.cpu else float("nan")

    def to_dict(self) -> dict:
        q1, q3 = (np.percentile(self.wall, [25, 75]) if self.wall else (np.nan, np.nan))
        return {"median_ms": round(self.median, 4), "iqr_ms": round(self.iqr, 4),
                "q1_ms": round(float(q1), 4), "q3_ms": round(float(q3), 4),
                "min_ms": round(float(np.min(self.wall)), 4) if self.wall else None,
                "cpu_median_ms": round(self.cpu_median, 4), "frames": self.n,
                "load_before": round(self.load_before, 2), "load_after": round(self.load_after, 2),
                "batch_medians_ms": self.batch_medians or [round(self.median, 4)],
                "wall_ms": [round(x, 4) for x in self.wall]}


def measure(fn, finish, warmup: int, frames: int) -> Stats:
    """Call ``fn()`` ``warmup`` times, then ``frames`` times timed, each timed call followed by
    ``finish()`` inside the timed region."""
    for _ in range(warmup):
        fn()
        finish()
    st = Stats(load_before=loadavg())
    for _ in range(frames):
        c0 = time.process_time()
        t0 = time.perf_counter()
        fn()
        finish()
        st.wall.append((time.perf_counter() - t0) * 1e3)
        st.cpu.append((time.process_time() - c0) * 1e3)
    st.load_after = loadavg()
    return st


def per_pass(render, frames: int) -> dict:
    """Median ms per pass over ``frames`` calls of ``render()`` -> Frame rendered with
    ``RenderRequest(timing=True)`` (every pass is then followed by ``ctx.finish()``, which
    serialises the chain: the sum of the passes exceeds the pipelined frame time)."""
    acc: dict = {}
    for _ in range(frames):
        f = render()
        for k, v in f.timings.items():
            acc.setdefault(k, []).append(v)
    return {k: round(float(np.median(v)), 4) for k, v in acc.items()}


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
