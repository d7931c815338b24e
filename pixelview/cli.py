"""pixelview's command line: argument parsing, then library calls, nothing else.

Every command is a real subcommand of one parser (``COMMANDS``): its module adds its options
(``add_arguments(parser)``) and runs the parsed arguments (``run(args)``); a new option goes
into that module's ``add_arguments``, a new command into ``COMMANDS``. ``pixelview [MODEL]``
without a command is ``pixelview view [MODEL]``. Bad input ends in one line on stderr and a
non-zero exit, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from dataclasses import dataclass
from importlib import import_module
from typing import Sequence

from . import __version__, headless
from .buffers import write_frame_buffers
from .errors import ParamError, PixelviewError
from .gpu.context import GPU
from .image_files import check_output_folder, image_format
from .params import ChainParams
from .params_cli import OneLineParser, add_param_arguments, params_from_args
from .presets import load_preset, write_png
from .scene.readers import limits
from .styles import add_argument as add_style, apply_style
from .watch import follow

@dataclass(frozen=True)
class Command:
    """A subcommand: ``module`` (relative to the package) provides the functions named
    ``add`` (``add(parser)``: its options) and ``run`` (``run(args) -> int``); ``usage`` is its
    line in ``pixelview --help``."""

    name: str
    help: str
    module: str
    usage: str
    add: str = "add_arguments"
    run: str = "run"


COMMANDS = (
    Command("view", "open the viewer (default)", ".viewer.options",
            "pixelview [MODEL] [options]          the viewer (the bundled scene without MODEL)"),
    Command("render", "render a model (glTF, GLB, OBJ, PLY, STL)", ".cli",
            "pixelview render MODEL -o OUT.png    headless render through the whole chain",
            add="add_model_arguments", run="run_chain"),
    Command("stylize", "pixelate and dither a 2-D image", ".cli",
            "pixelview stylize IMAGE -o OUT.png   edges, pixelation and dither on an image",
            add="add_image_arguments", run="run_chain"),
    Command("sprites", "sprite sheets, .aseprite, Godot, GIF/APNG (docs/sprites.md)",
            ".sprites.cli",
            "pixelview sprites MODEL|DIR -o S.png sprite sheets, .aseprite, Godot, GIF/APNG"),
    Command("bench", "speed and accuracy report (docs/benchmarks.md)", ".bench.command",
            "pixelview bench [--quick]            speed and accuracy report "
            "(docs/benchmarks.md)\n"
            "  pixelview bench stability            crawl and flicker under camera moves "
            "(docs/stability.md)", run="command"),
)
NAMES = tuple(c.name for c in COMMANDS)


def _common(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument("input", metavar=what.upper(), help=f"the {what} file")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png",
                   help="the final image, its format from the extension: .png (every "
                        "parameter embedded as PNG text) or .webp (lossless); .jpg only with "
                        "--lossy")
    p.add_argument("--lossy", action="store_true",
                   help="allow a lossy .jpg output (refused otherwise: it smears pixel art)")
    p.add_argument("--scale", type=int, default=1,
                   help="integer nearest-neighbour upscale of the written image")
    p.add_argument("--preset", metavar="FILE",
                   help="start from the parameters of a .json preset or a pixelview PNG")
    add_style(p)
    p.add_argument("--dump-stages", metavar="DIR",
                   help="write every stage as float32 .npy and .png into DIR")
    p.add_argument("--gl-version", type=int, choices=(330, 430), default=None,
                   help="cap the OpenGL version the chain uses (330 = the OpenGL 3.3 path)")
    p.add_argument("--timing", action="store_true",
                   help="print the time of each pass (CPU wall time around ctx.finish())")
    if what == "model":
        limits.add_arguments(p)
        p.add_argument("--watch", action="store_true",
                       help="re-render whenever the model or a file it references changes on "
                       "disk, until Ctrl-C (docs/watch.md)")
    add_param_arguments(p, ("lighting", "edge", "pixelate", "dither", "art", "camera", "output",
                           "lod") if what == "model" else ("edge", "pixelate", "dither", "art",
                                                           "output"))


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog="pixelview", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Live pixel art from glTF, GLB, OBJ, PLY and STL models, on the GPU "
                    "(Hou et al. 2023, real-time pixelated non-photorealistic rendering).",
        epilog="\n".join("  " + c.usage for c in COMMANDS)
               + "\n  pixelview COMMAND --help             every option of a command")
    p.add_argument("--version", action="version", version=f"pixelview {__version__}",
                   help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for c in COMMANDS:
        module = import_module(c.module, __package__)
        sp = sub.add_parser(c.name, help=c.help,
                            description=getattr(module, "DESCRIPTION", None) or c.help)
        getattr(module, c.add)(sp)
        sp.set_defaults(run=getattr(module, c.run))
    return p


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """``pixelview render``'s options."""
    _common(p, "model")


def add_image_arguments(p: argparse.ArgumentParser) -> None:
    """``pixelview stylize``'s options."""
    _common(p, "image")


def _params(args) -> ChainParams:
    base = load_preset(args.preset) if args.preset else ChainParams()
    if args.style:
        base = apply_style(args.style, base)
    return params_from_args(args, base)


def run_chain(args) -> int:
    """``pixelview render`` / ``stylize`` with parsed ``args``."""

    image_format(args.output, args.lossy)          # a format we cannot write: before rendering
    check_output_folder(args.output)
    params = _params(args)
    load_limits = None
    if args.command == "render":
        load_limits = limits.from_args(args)
    gpu = GPU.headless(max_version=args.gl_version)
    if getattr(args, "watch", False):
        try:
            return follow(args.input, lambda: _write_one(args, params, gpu, load_limits))
        finally:
            gpu.release()
    _write_one(args, params, gpu, load_limits)
    gpu.release()
    return 0


def _write_one(args, params, gpu, load_limits=None):
    """Render or stylize ``args.input`` once and write the outputs; returns the Result (its
    ``files``: what the model read)."""

    dump = args.dump_stages is not None
    request = headless.dump_request(timing=args.timing, dump=dump)
    if args.command == "render":
        result = headless.render_file(args.input, params, gpu=gpu, request=request,
                                      limits=load_limits)
    else:
        result = headless.stylize_file(args.input, params, gpu=gpu, request=request)
        params = params.set("output", size=result.frame.size)   # the image's own size
    with result:
        for w in result.warnings:
            print(f"pixelview: warning: {w}", file=sys.stderr)
        for e in result.errors:
            print(f"pixelview: error: {e}", file=sys.stderr)
        image = result.image if params.output.transparent else result.image[..., :3]
        path = write_png(args.output, image, params, scale=args.scale, allow_lossy=args.lossy)
        if params.output.buffers:
            if args.command != "render":
                raise ParamError("--buffers needs a 3-D model (render): an image has no depth")
            h0, w0 = result.image.shape[:2]
            for b in write_frame_buffers(path, result.frame, (w0 * args.scale, h0 * args.scale)):
                print(f"wrote {b}")
        if dump:
            headless.dump_stages(result.frame, args.dump_stages)
        if args.timing:
            for name, ms in result.frame.timings.items():
                print(f"{name:16s} {ms:8.2f} ms")
            print(f"{'total':16s} {sum(result.frame.timings.values()):8.2f} ms "
                  "(CPU wall time around ctx.finish())")
        h, w = result.image.shape[:2]
        print(f"wrote {path} ({w}x{h}, pixel size {params.pixelate.pixel_size})", flush=True)
    return result


def _warning_line(message, category, filename, lineno, file=None, line=None) -> None:
    """Python warnings (numpy's RuntimeWarning, a library's DeprecationWarning) as one
    ``pixelview: warning:`` line, never the two-line source echo: stderr holds only our lines.
    The causes pixelview knows of are handled where they arise; this is the last guard."""
    text = " ".join(str(message).split())
    where = f"{os.path.basename(filename)}:{lineno}"
    print(f"pixelview: warning: {category.__name__}: {text} ({where})", file=file or sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    warnings.showwarning = _warning_line
    if not argv or argv[0] not in NAMES and argv[0] not in ("-h", "--help", "--version"):
        argv = ["view"] + argv          # the default command
    try:
        args = build_parser().parse_args(argv)
        args.argv = argv[1:]            # the command's own words (the bench report quotes them)
        return args.run(args)
    except PixelviewError as e:
        print(f"pixelview: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        where = f"{e.filename}: " if getattr(e, "filename", None) else ""
        print(f"pixelview: error: {where}{e.strerror or e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as e:  # noqa: BLE001 - one line for users, the traceback on request
        if os.environ.get("PIXELVIEW_DEBUG"):
            raise
        print(f"pixelview: internal error: {type(e).__name__}: {e} "
              "(set PIXELVIEW_DEBUG=1 for the traceback)", file=sys.stderr)
        return 3


if __name__ == "__main__":
    raise SystemExit(main())
