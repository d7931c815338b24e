"""``pixelview bench``: speed against error, the paper's tables side by side, and OpenCV.

    pixelview bench                 the full benchmark: docs/benchmarks.md, docs/bench/*.png,
                                    docs/bench/bench.json (several minutes)
    pixelview bench --quick         the same code path on small cases (under a minute), into a
                                    scratch folder (``quick_out()``) so that the committed
                                    docs/benchmarks.md is never overwritten by a quick run
    pixelview bench --out DIR       write DIR/benchmarks.md and DIR/bench/

Headless (EGL). The modules: ``timing`` (the measurement rules), ``machine`` (machine and driver
strings, memory bandwidth), ``scenes`` and ``cases`` (what is measured, the paper's tables),
``runner`` (the sections), ``accuracy`` (errors against the float64 reference),
``opencv_chain`` (the CPU chain), ``traffic`` (bytes per frame), ``report``, ``analysis`` and
``plots`` (the outputs).
"""

from __future__ import annotations

import argparse
import getpass
import json
import shlex
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..gpu.context import GPU
from ..params_cli import OneLineParser
from . import analysis, gpu, plots, report, stability_cli as stability
from .cases import Cases
from .machine import machine_info
from .runner import SECTIONS, Bench, run_all
from .timing import loadavg


DESCRIPTION = __doc__.split("\n\n")[0]


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="pixelview bench", description=DESCRIPTION)
    add_arguments(p)
    return p


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``pixelview bench`` and its subcommand ``stability``."""

    sub = p.add_subparsers(dest="bench_command", metavar="STUDY", parser_class=OneLineParser)
    stability.add_arguments(sub.add_parser(
        "stability", help="crawl and flicker under camera moves (docs/stability.md)",
        description=stability.DESCRIPTION))
    gpu.add_arguments(sub.add_parser(
        "gpu", help="the first run on a real GPU: Table 2 with timer queries (issue 21)",
        description=gpu.DESCRIPTION))
    p.add_argument("--quick", action="store_true",
                   help="small cases and few frames: the same code path in under a minute")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="folder of benchmarks.md; plots and bench.json go to DIR/bench "
                        "(default: docs; with --quick a scratch folder, printed at the end)")
    p.add_argument("--only", nargs="+", choices=SECTIONS, metavar="SECTION",
                   help=f"run only these sections ({', '.join(SECTIONS)})")
    p.add_argument("--frames", type=int, help="timed frames per row (default 15, quick 3)")
    p.add_argument("--warmup", type=int, help="warm-up frames per row (default 3, quick 1)")
    p.add_argument("--batches", type=int,
                   help="sweeps over each section's rows, each row keeping its least disturbed "
                        "batch (default 2, quick 1): other processes only ever add time")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines on stderr")


def quick_out() -> Path:
    """Where ``--quick`` writes without ``--out``: a per-user scratch folder, never the checkout."""
    return Path(tempfile.gettempdir()) / f"pixelview-bench-quick-{getpass.getuser()}"


def out_dir(args) -> Path:
    """The report's folder: ``--out``, else the scratch folder for a quick run, else ``docs``."""
    if args.out is not None:
        return Path(args.out)
    return quick_out() if args.quick else Path("docs")


def run(argv=None) -> dict:
    """Run the benchmark; returns the results dict (also written to ``<out>/bench/bench.json``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    return run_args(build_parser().parse_args(argv), argv)


def run_args(args, argv=()) -> dict:
    """The benchmark of parsed ``args`` (``argv``: the command line, for the report)."""

    cases = Cases.make(args.quick)
    if args.frames:
        cases.frames = max(1, args.frames)
    if args.warmup is not None:
        cases.warmup = max(0, args.warmup)
    if args.batches:
        cases.batches = max(1, args.batches)
    out = out_dir(args)
    bench_dir = out / "bench"
    bench_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    gpu = GPU.headless()
    try:
        b = Bench(gpu=gpu, cases=cases, log=None if args.quiet else sys.stderr)
        res: dict = {"command": " ".join(["pixelview bench"] + [shlex.quote(a) for a in argv]),
                     "date": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
                     "load_start": loadavg(), "machine": machine_info(gpu),
                     "cases": {k: v for k, v in vars(cases).items() if k != "extra"}}
        res["default_triangles"] = b.default_scene().triangle_count
        with gpu.activate():
            res.update(run_all(b, args.only))
        res["load_end"] = loadavg()
        res["run_seconds"] = time.perf_counter() - t0
    finally:
        gpu.release()
    names = [] if args.no_plots or not plots.available() else plots.write_all(res, bench_dir)
    res["plots"] = names
    res["no_plots"] = bool(args.no_plots)
    with open(bench_dir / "bench.json", "w", encoding="utf-8") as f:
        json.dump(res, f, indent=1, default=_json_default)
    md = report.write(res, names, analysis.analysis(res))
    (out / "benchmarks.md").write_text(md, encoding="utf-8")
    if not args.quiet or (args.quick and args.out is None):
        print(f"wrote {out / 'benchmarks.md'}, {bench_dir / 'bench.json'} and {len(names)} plots "
              f"in {res['run_seconds']:.0f} s", file=sys.stderr)
    return res


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.bool_,)):
        return bool(o)
    if isinstance(o, (tuple, set)):
        return list(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def command(args) -> int:
    """``pixelview bench [STUDY]`` with parsed ``args`` (``args.argv``: the words after
    ``bench``, quoted in the report)."""
    if args.bench_command == "stability":
        return stability.command(args)
    if args.bench_command == "gpu":
        return gpu.command(args)
    run_args(args, getattr(args, "argv", ()))
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    return command(args)
