"""``pixelview sprites``: the command's options and what it runs (one model, a folder of models
in parallel or on a Dask cluster, or one model followed with ``--watch``). The sheets themselves
are ``pixelview/sprites/render.py``."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

from .atlas import PAGE_PIXELS
from .batch import JobRunner, SpriteJob, run_batch, run_job
from ..errors import ParamError, PixelviewError
from .export.formats import FORMATS, parse_formats
from ..image_files import check_output_folder, image_format
from ..params import ChainParams
from ..params_cli import OneLineParser, add_param_arguments, params_from_args
from ..presets import load_preset
from ..scene.readers import limits
from ..scene.readers.load import READERS
from .render import SPRITE_DEFAULTS
from . import render as _sheets
from ..styles import SPRITES_DEFAULT, add_argument as add_style, apply_style
from ..watch import follow


def model_files(folder) -> list[Path]:
    return sorted(p for p in Path(folder).iterdir()
                  if p.is_file() and p.suffix.lower() in READERS)


DESCRIPTION = _sheets.__doc__.split("\n\n")[0]


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="pixelview sprites", description=DESCRIPTION)
    add_arguments(p)
    return p


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``pixelview sprites``."""
    p.add_argument("input", metavar="MODEL", help="a model file, or a folder of models")
    p.add_argument("-o", "--output", required=True, metavar="SHEET.png",
                   help="the sheet (.png or lossless .webp); for a folder, the folder the "
                        "sheets go in")
    p.add_argument("--format", nargs="+", default=["png"], metavar="FMT",
                   help=f"one or more of {', '.join(FORMATS)} (docs/sprites.md; default png)")
    p.add_argument("--trim", action="store_true",
                   help="cut every frame to its opaque pixels (spriteSourceSize / sourceSize)")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="worker processes for a folder (default: the cores)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run a folder's models on the Dask cluster at ADDRESS "
                        "(tcp://host:8786; workers need pixelview and the same paths)")
    p.add_argument("--scale", type=int, default=1, help="integer nearest-neighbour upscale")
    p.add_argument("--lossy", action="store_true",
                   help="allow a lossy .jpg sheet (refused otherwise: it smears pixel art)")
    p.add_argument("--preset", metavar="FILE", help="start from a preset or pixelview PNG")
    add_style(p, f"{SPRITES_DEFAULT}, or none with --preset")
    p.add_argument("--gl-version", type=int, choices=(330, 430), default=None)
    p.add_argument("--page-pixels", type=int, default=PAGE_PIXELS, metavar="N",
                   help=f"frames are rendered together on atlas pages of at most N pixels "
                        f"(default {PAGE_PIXELS:,}: bounded memory; 0 = one frame at a time; "
                        f"the same bytes either way: docs/sprites.md, \"Atlas batching\")")
    limits.add_arguments(p)
    add_param_arguments(p, ("lighting", "edge", "pixelate", "dither", "art", "camera",
                            "output", "sprites"), skip={("output", "size"), ("output", "transparent")})
    p.add_argument("--watch", action="store_true",
                   help="re-render the sheet whenever the model or a file it references "
                   "changes on disk, until Ctrl-C (docs/watch.md)")


def plan_jobs(args, params: ChainParams, formats, limits=None) -> list:
    """The batch's jobs, after every check that needs no rendering: the output folder, the
    sheet format, two models writing one name."""
    src = Path(args.input)
    if src.is_dir():
        models = model_files(src)
        if not models:
            raise PixelviewError(f"{src}: no model files (.glb .gltf .obj .ply .stl)")
        out_dir = Path(args.output)
        if out_dir.suffix.lower() in (".png", ".webp", ".jpg", ".jpeg"):
            raise PixelviewError("for a folder of models, -o names a folder")
        by_name = {}
        for m in models:
            key = m.stem.lower()
            if key in by_name:
                raise PixelviewError(f"{by_name[key].name} and {m.name} would both write "
                                     f"{out_dir / (m.stem + '.png')}: rename one")
            by_name[key] = m
        check_output_folder(out_dir, folder=True)     # made here when its parent exists
        pairs = [(m, out_dir / f"{m.stem}.png") for m in models]
    else:
        if not src.exists():
            raise PixelviewError(f"{src.name}: file not found")
        image_format(args.output, args.lossy)
        check_output_folder(args.output)
        pairs = [(src, Path(args.output))]
    if args.scheduler:      # workers elsewhere: the same absolute paths on a shared disk
        pairs = [(m.resolve(), o.resolve()) for m, o in pairs]

    d = params.to_dict()
    lim = None if limits is None else dataclasses.asdict(limits)
    return [SpriteJob(str(m), str(o), d, formats, args.scale, args.trim, args.gl_version, lim,
                      args.page_pixels) for m, o in pairs]


def _watch_job(job) -> int:
    """``--watch``: the one sheet again after every change of the model's files (one runner,
    its context and pipeline, for the whole watch)."""
    runner = JobRunner()

    def once():
        res = runner.run(job)
        for w in res.warnings:
            print(f"pixelview: warning: {w}", file=sys.stderr)
        if res.error is not None:
            raise PixelviewError(res.error)
        print(f"wrote {', '.join(res.written)}", flush=True)
        return runner.pipe.scene.scene      # its files are watched
    try:
        return follow(job.model, once)
    finally:
        runner.release()


def main(argv=None) -> int:
    return run(build_parser().parse_args(list(argv or [])))


def sheet_params_of(args) -> ChainParams:
    """The sheet's parameters: a ``--preset`` (or the defaults), the style over it (``--style``;
    without it ``styles.SPRITES_DEFAULT``, unless a preset was given), the sprite defaults,
    then the options given."""
    base = load_preset(args.preset) if args.preset else ChainParams()
    style = args.style or (None if args.preset else SPRITES_DEFAULT)
    if style:
        base = apply_style(style, base)
    return params_from_args(args, base.apply(SPRITE_DEFAULTS))


def run(args) -> int:
    """``pixelview sprites`` with parsed ``args``."""
    load_limits = limits.from_args(args)          # also carried by every job (workers)
    formats = parse_formats(args.format)
    if args.jobs is not None and args.jobs < 1:
        raise ParamError(f"--jobs must be at least 1, not {args.jobs}")
    if args.page_pixels < 0:
        raise ParamError(f"--page-pixels must be 0 (one frame at a time) or more, not "
                         f"{args.page_pixels}")
    params = sheet_params_of(args)
    jobs = plan_jobs(args, params, formats, load_limits)
    if args.watch:
        if len(jobs) != 1 or args.scheduler:
            raise PixelviewError("--watch follows one model file, not a folder")
        return _watch_job(jobs[0])
    if len(jobs) == 1 and not args.scheduler:
        res = run_job(jobs[0])
        for w in res.warnings:
            print(f"pixelview: warning: {w}", file=sys.stderr)
        if res.error is not None:
            raise PixelviewError(res.error)
        print(f"wrote {', '.join(res.written)}")
        return 0
    n = args.jobs or os.cpu_count() or 1
    t0 = time.perf_counter()
    results = run_batch(jobs, n, args.scheduler)
    failed = [r for r in results if r.error is not None]
    dt = time.perf_counter() - t0
    print(f"wrote {len(jobs) - len(failed)} sheets to {Path(args.output)} in {dt:.1f} s "
          f"({60.0 * len(jobs) / max(dt, 1e-9):.1f} models/min"
          + (f", {'Dask ' + args.scheduler if args.scheduler else f'{min(n, len(jobs))} jobs'})")
          + (f"; {len(failed)} failed: {', '.join(Path(r.model).name for r in failed)}"
             if failed else ""))
    return 1 if failed else 0
