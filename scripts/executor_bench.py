"""Frame times of two checkouts of pixelview side by side (issue 25: the typed steps and the
executor loop against the code before them): each checkout renders the bundled default scene
at 320x180 on the paper and the fast path, 25 frames after a warm-up (the best wall time and
the median CPU time of the process, llvmpipe's threads included), in its own process, the two taking turns ``REPEATS`` times (the order alternating); the best of each is
reported.

    python scripts/executor_bench.py OLD_CHECKOUT [NEW]     (alone on the machine: an
    exclusive lock around it where the machine is shared)
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPEATS, FRAMES, WARMUP = 6, 25, 5

WORKER = r"""
import json, sys, time
from pixelview.bench import cases as C
from pixelview.bench.scenes import default_scene
from pixelview.chain.pipeline import headless_pipeline
out = {}
with headless_pipeline(default_scene()) as pipe:
    for name, make in (("paper", C.paper_path), ("fast", C.fast_path)):
        p = make(C.base_params((320, 180), 4))
        for _ in range(%d):
            pipe.render(p)
        ts, cpu = [], []
        for _ in range(%d):
            t, c = time.perf_counter(), time.process_time()
            pipe.render(p).final_rgba8()
            ts.append((time.perf_counter() - t) * 1e3)
            cpu.append((time.process_time() - c) * 1e3)
        out[name] = min(ts)
        out[name + " cpu"] = sorted(cpu)[len(cpu) // 2]
print(json.dumps(out))
""" % (WARMUP, FRAMES)


def run(checkout: Path) -> dict:
    r = subprocess.run([sys.executable, "-c", WORKER], cwd=checkout, capture_output=True,
                       text=True, check=True, env={"PYTHONPATH": str(checkout), "PATH": ""})
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(old: str, new: str = ".") -> None:
    best: dict = {}
    runs = (("before", Path(old)), ("after", Path(new)))
    for r in range(REPEATS):          # the order alternates: neither is always first
        for label, path in runs if r % 2 == 0 else runs[::-1]:
            for path_name, ms in run(path.resolve()).items():
                key = (label, path_name)
                best[key] = min(best.get(key, float("inf")), ms)
    for path_name in ("paper", "fast", "paper cpu", "fast cpu"):
        b, a = best[("before", path_name)], best[("after", path_name)]
        what = "median CPU time (all threads)" if "cpu" in path_name else "best wall time"
        print(f"{path_name.split()[0]}, {what}: before {b:.2f} ms, after {a:.2f} ms "
              f"({a / b:.3f}x)")


if __name__ == "__main__":
    main(*sys.argv[1:])
