"""The test suite's speed at two checkouts (issue 25, "the test suite at least as fast"), on the
same test files: each checkout runs ``pytest -q -p no:cacheprovider FILES`` in its own process
(the order ABBA: before, after, after, before), with a JUnit report of every test's time.
Reported per run: the tests, their wall time and the CPU time of the pytest process and its
children (llvmpipe's threads included); then, over the tests that exist in both checkouts (the
same node id: the new tests do not count against the new code), the sum of their times before
and after, and the ratio.

    python scripts/suite_speed.py OLD_CHECKOUT [NEW] [TEST_FILE ...]

The test files default to ``FILES`` (those of the chain: the plan, the golden images, the
parity tests, the float64 chain; the CLI's, 200 s of subprocesses, are left out to keep one run
under the lock short); each must exist in both checkouts. The test data is
``$PIXELVIEW_TESTDATA`` (default: ../shared/testdata/models beside this repository). Alone on
the machine (an exclusive lock around it where the machine is shared).
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

FILES = ("tests/test_plan.py", "tests/test_golden.py", "tests/test_gpu_parity.py",
         "tests/test_reference_chain.py")


def run(checkout: Path, files, data: str) -> dict:
    """One pytest run in ``checkout``: {node id: seconds}, wall, CPU, passed / failed."""
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "junit.xml"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                            f"--junitxml={report}", *files], cwd=checkout,
                           capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": str(checkout),
                                "PIXELVIEW_TESTDATA": data})
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        times = {}
        for case in ET.parse(report).getroot().iter("testcase"):
            times[f"{case.get('classname')}::{case.get('name')}"] = float(case.get("time", 0))
    return {"times": times, "wall": wall, "cpu": cpu, "rc": r.returncode,
            "tail": r.stdout.strip().splitlines()[-1] if r.stdout.strip() else r.stderr[-300:]}


def main(argv: list[str]) -> None:
    old = Path(argv[0]).resolve()
    new = Path(argv[1] if len(argv) > 1 else ".").resolve()
    files = tuple(argv[2:]) or FILES
    data = os.environ.get("PIXELVIEW_TESTDATA") or str(
        Path(__file__).resolve().parents[2] / "shared" / "testdata" / "models")
    runs = {"before": [], "after": []}
    for label, path in (("before", old), ("after", new), ("after", new), ("before", old)):
        got = run(path, files, data)
        runs[label].append(got)
        print(f"{label} ({path}): {len(got['times'])} tests, wall {got['wall']:.1f} s, CPU "
              f"{got['cpu']:.1f} s, exit {got['rc']}: {got['tail']}", flush=True)
    common = set.intersection(*(set(g["times"]) for rs in runs.values() for g in rs))
    for k in ("before", "after"):
        sums = [sum(g["times"][n] for n in common) for g in runs[k]]
        runs[k] = min(sums)
    b, a = runs["before"], runs["after"]
    print(f"{len(common)} tests in both checkouts: their summed time, best of two runs: before "
          f"{b:.1f} s, after {a:.1f} s ({a / b:.3f}x)")


if __name__ == "__main__":
    main(sys.argv[1:])
