"""Frame times of two checkouts of pixelview side by side (issue 25: the typed steps and the
executor loop against the code before them), paired frame batch by frame batch.

Each checkout runs in its own process (its own code, the same interpreter), both started at
once and kept: they render the bundled default scene at 320x180 (PixelSize 4) on the paper and
the fast path. After a warm-up the two take turns, ``ROUNDS`` rounds of one batch of
``BATCH`` frames each per path (the order alternating every round), so a change of the machine's
load hits both sides of a round alike; a batch's time is its best frame (wall) and its median
CPU time (the process, llvmpipe's threads included). Reported: the median and the quartiles of
the rounds' ratios after / before, and the best frame of each side. ``--procs N`` repeats the
whole thing with N fresh process pairs (the ratio of a process pair can differ: memory layout,
which process started first).

    python scripts/executor_bench.py OLD_CHECKOUT [NEW] [--rounds R] [--procs N]
                                     [--timings] [--profile]

``--timings``: per pass medians (``RenderRequest(timing=True)``, ``Frame.timings``) of 25 frames
per side and path, after the rounds. ``--profile``: 25 paper frames per side under cProfile,
the functions with the most own time (stderr).

Alone on the machine (an exclusive lock around it where the machine is shared).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROUNDS, BATCH, WARMUP = 40, 5, 10

WORKER = r"""
import json, sys, time
from pixelview.bench import cases as C
from pixelview.bench.scenes import default_scene
try:                 # the layout of issue 25 item 5
    from pixelview.chain.pipeline import headless_pipeline
    from pixelview.chain.request import RenderRequest
except ImportError:  # a checkout before it (d8e8426)
    from pixelview.pipeline import headless_pipeline
    from pixelview.request import RenderRequest
BATCH, WARMUP = %d, %d
with headless_pipeline(default_scene()) as pipe:
    params = {n: make(C.base_params((320, 180), 4))
              for n, make in (("paper", C.paper_path), ("fast", C.fast_path))}
    for p in params.values():
        for _ in range(WARMUP):
            pipe.render(p).final_rgba8()
    print("ready", flush=True)
    for line in sys.stdin:
        cmd, name = line.split()
        p = params[name]
        out = {}
        if cmd == "batch":
            ts, cpu = [], []
            for _ in range(BATCH):
                t, c = time.perf_counter(), time.process_time()
                pipe.render(p).final_rgba8()
                ts.append((time.perf_counter() - t) * 1e3)
                cpu.append((time.process_time() - c) * 1e3)
            out = {"wall": min(ts), "cpu": sorted(cpu)[len(cpu) // 2]}
        elif cmd == "timings":
            per = {}
            for _ in range(25):
                for k, v in pipe.render(p, RenderRequest(timing=True)).timings.items():
                    per.setdefault(k, []).append(v)
            out = {k: sorted(v)[len(v) // 2] for k, v in per.items()}
        elif cmd == "profile":
            import cProfile, pstats
            prof = cProfile.Profile()
            prof.enable()
            for _ in range(25):
                pipe.render(p).final_rgba8()
            prof.disable()
            pstats.Stats(prof, stream=sys.stderr).sort_stats("tottime").print_stats(18)
            sys.stderr.flush()
        print(json.dumps(out), flush=True)
"""


class Side:
    """One checkout's worker process."""

    def __init__(self, checkout: Path) -> None:
        self.checkout = checkout
        self.proc = subprocess.Popen([sys.executable, "-c", WORKER % (BATCH, WARMUP)],
                                     cwd=checkout, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True,
                                     env={"PYTHONPATH": str(checkout), "PATH": ""})

    def wait_ready(self) -> None:
        line = self.proc.stdout.readline()
        if line.strip() != "ready":
            raise SystemExit(f"{self.checkout}: the worker did not start ({line!r})")

    def ask(self, cmd: str, path: str) -> dict:
        self.proc.stdin.write(f"{cmd} {path}\n")
        self.proc.stdin.flush()
        return json.loads(self.proc.stdout.readline())

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def quartiles(xs: list[float]) -> tuple[float, float, float]:
    q = statistics.quantiles(xs, n=4)
    return q[0], statistics.median(xs), q[2]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new", nargs="?", default=".")
    ap.add_argument("--rounds", type=int, default=ROUNDS)
    ap.add_argument("--procs", type=int, default=1)
    ap.add_argument("--timings", action="store_true")
    ap.add_argument("--profile", action="store_true")
    a = ap.parse_args(argv)
    paths = ("paper", "fast")
    ratios = {(p, k): [] for p in paths for k in ("wall", "cpu")}
    best = {}
    for n in range(a.procs):
        sides = {"before": Side(Path(a.old).resolve()), "after": Side(Path(a.new).resolve())}
        for s in sides.values():
            s.wait_ready()
        order = ("before", "after")
        per_pair = {(p, k): [] for p in paths for k in ("wall", "cpu")}
        for r in range(a.rounds):
            for path in paths:
                got = {label: sides[label].ask("batch", path)
                       for label in (order if r % 2 == 0 else order[::-1])}
                for k in ("wall", "cpu"):
                    per_pair[(path, k)].append(got["after"][k] / got["before"][k])
                    for label in order:
                        key = (label, path, k)
                        best[key] = min(best.get(key, float("inf")), got[label][k])
        for key, xs in per_pair.items():
            ratios[key] += xs
        print(f"process pair {n + 1}: " + ", ".join(
            f"{p} {k} {statistics.median(per_pair[(p, k)]):.3f}x" for p, k in per_pair),
            flush=True)
        if a.timings:
            for path in paths:
                t = {label: sides[label].ask("timings", path) for label in order}
                print(f"  {path} per pass (median of 25, ms, before -> after): " + ", ".join(
                    f"{k} {t['before'][k]:.3f} -> {t['after'][k]:.3f}"
                    for k in t["before"] if k in t["after"]))
        if a.profile and n == 0:
            for label in order:
                print(f"--- cProfile, {label} ({sides[label].checkout})", file=sys.stderr,
                      flush=True)
                sides[label].ask("profile", "paper")
        for s in sides.values():
            s.close()
    for (path, k), xs in ratios.items():
        q1, med, q3 = quartiles(xs)
        what = "median CPU time of a batch" if k == "cpu" else "best frame of a batch"
        b, af = best[("before", path, k)], best[("after", path, k)]
        print(f"{path}, {what}: after / before median {med:.3f}x (quartiles {q1:.3f}-"
              f"{q3:.3f}, {len(xs)} rounds of {BATCH} frames); best before {b:.2f} ms, "
              f"after {af:.2f} ms")


if __name__ == "__main__":
    main()
