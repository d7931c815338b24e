"""``pixelview bench stability``: the command line of the stability benchmark (the measurement
is pixelview/bench/stability.py, its report pixelview/bench/stability_report.py)."""

from __future__ import annotations

import argparse
import sys
import time

from ..params import ChainParams
from ..params_cli import OneLineParser, parse_size
from .stability import DESCRIPTION, DISTANCE, run, run_variants
from .stability_motion import command as animation_command
from .stability_causes import command as causes_command
from .stability_texels import command as texels_command
from .stability_report import format_table, format_variants, write_images, write_report

__all__ = ["DESCRIPTION", "add_arguments", "command", "main"]


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of ``pixelview bench stability``."""
    ap.add_argument("--model", help="model to render (default: the bundled scene)")
    ap.add_argument("--size", default=(320, 200), type=parse_size, metavar="WxH",
                    help="render size (default 320x200)")
    ap.add_argument("--frames", type=int, default=9, help="frames per sequence (default 9)")
    ap.add_argument("--pixel-size", type=int, default=None, help="PixelSize (default: schema)")
    ap.add_argument("--output", "-o", help="write the Markdown report here (e.g. "
                    "docs/stability.md)")
    ap.add_argument("--images", help="write example PNGs into this folder")
    ap.add_argument("--animation", action="store_true",
                    help="the animation, turntable, rigid-move and style rows instead (every "
                    "clip of the shared animated models, or --model's; "
                    "bench/stability_motion.py)")
    ap.add_argument("--texels", action="store_true",
                    help="the continuous orbit with the surface texels (pixelate.grid surface) "
                    "against the screen grid, and their frame times (bench/stability_texels.py)")
    ap.add_argument("--causes", action="store_true",
                    help="what the spurious change of a few animation clips is made of, and what "
                    "the surface texels leave of it (bench/stability_causes.py)")


def main(argv=None) -> int:
    """``python -m pixelview.bench.stability_cli`` (the same as ``pixelview bench stability``)."""
    ap = OneLineParser(prog="pixelview bench stability", description=DESCRIPTION)
    add_arguments(ap)
    return command(ap.parse_args(list(argv or [])))


def command(args) -> int:
    """``pixelview bench stability`` with parsed ``args``."""
    if getattr(args, "animation", False):
        return animation_command(args)
    if getattr(args, "texels", False):
        return texels_command(args)
    if getattr(args, "causes", False):
        return causes_command(args)
    size = tuple(args.size)
    base = ChainParams().set("camera", distance=DISTANCE)
    if args.pixel_size:
        base = base.set("pixelate", pixel_size=args.pixel_size)
    t0 = time.perf_counter()

    def progress(r):
        print(f"  {r['projection']:12s} {r['move']:5s} {r['camera']:4s} {r['anchor']:7s} "
              f"spurious {100 * r['spurious']:7.3f} %  naive {100 * r['naive']:6.2f} %  "
              f"({r['seconds']:.1f} s)", file=sys.stderr, flush=True)

    rows = run(args.model, size, args.frames, base=base, progress=progress)
    variants = run_variants(args.model, size, args.frames, base=base,
                            progress=lambda r: print(f"  orbit variant {r['label']:40s} "
                                                     f"{100 * r['spurious']:7.3f} %",
                                                     file=sys.stderr, flush=True))
    print(format_table(rows))
    print()
    print(format_variants(variants))
    if args.output:
        write_report(rows, variants, args.output, args.images, size, args.frames, args.model,
                     base, time.perf_counter() - t0)
    elif args.images:
        write_images(args.images, args.model, size, base)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
