"""The viewer's command-line options (``pixelview view``), without importing the window code:
``pixelview render --help`` builds every subcommand's parser and must stay light."""

from __future__ import annotations

import argparse
import sys

from ..errors import PixelviewError
from ..params_cli import OneLineParser, add_param_arguments, params_from_args, size_type
from ..presets import load_preset
from ..scene.readers import limits
from ..styles import add_argument as add_style, apply_style
from .state import STATE_EVERY, ViewerOptions

__all__ = ["STATE_EVERY", "add_arguments", "argument_parser", "main", "options_from_args",
           "parse_options", "run"]
MAX_SIDE = 16384


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", nargs="?", help="glTF / GLB / OBJ / PLY / STL file to open "
                   "(default: the bundled scene)")
    p.add_argument("--screenshot-dir", default="screenshots",
                   help="where F12 writes screenshots (default ./screenshots)")
    p.add_argument("--render-size", type=size_type(MAX_SIDE), metavar="WxH",
                   help="fixed render size (default: follow the window)")
    p.add_argument("--scale", type=int, default=1,
                   help="window pixels per render pixel when following the window")
    p.add_argument("--window-size", type=size_type(MAX_SIDE), default=(1280, 720),
                   metavar="WxH")
    p.add_argument("--preset", help="start with the parameters of a .json preset or a "
                   "screenshot .png")
    add_style(p)
    p.add_argument("--state-file", help="rewrite this JSON file with the viewer's state every "
                   f"{STATE_EVERY} frames (for tests and automation)")
    p.add_argument("--frames", type=int, default=0, help="quit after N frames (0: never)")
    p.add_argument("--max-fps", type=float, default=60.0, help="frame rate cap (0: none)")
    p.add_argument("--watch", action="store_true",
                   help="reload the model when it or a file it references changes on disk "
                   "(also a panel toggle; docs/watch.md)")
    p.add_argument("--clip", metavar="NAME|INDEX",
                   help="the animation clip to start playing (default: the model's first)")
    limits.add_arguments(p)
    add_param_arguments(p, ("lighting", "edge", "pixelate", "dither", "art", "camera", "lod"))


def argument_parser() -> argparse.ArgumentParser:
    p = OneLineParser(prog="pixelview", description="Live pixel art from 3-D models: the viewer. "
                      "Every chain parameter below sets the starting value of its slider.")
    add_arguments(p)
    return p


def options_from_args(a):
    """The ``ViewerOptions`` of parsed arguments (PixelviewError on a bad preset)."""
    load_limits = limits.from_args(a)      # every model the viewer loads
    base = load_preset(a.preset) if a.preset else None
    if a.style:
        base = apply_style(a.style, base)
    params = params_from_args(a, base)
    # the user chose where lighting runs (an option or a preset): the viewer keeps it
    chosen = a.preset is not None or getattr(a, "p__lighting__resolution", None) is not None
    return ViewerOptions(model=a.model, screenshot_dir=a.screenshot_dir,
                         render_size=a.render_size, scale=max(1, a.scale),
                         window_size=a.window_size, state_file=a.state_file, frames=a.frames,
                         max_fps=a.max_fps, params=params, fast_on_software=not chosen,
                         lod_on_software=a.preset is None
                         and getattr(a, "p__lod__mode", None) is None,
                         watch=a.watch, clip=a.clip, limits=load_limits)


def parse_options(argv=None) -> ViewerOptions:
    """The ``ViewerOptions`` of a command line (a bad preset: one line, exit status 1)."""
    a = argument_parser().parse_args(argv)
    try:
        return options_from_args(a)
    except PixelviewError as e:
        raise SystemExit(f"pixelview: error: {e}") from None


def open_window(options: ViewerOptions, backend=None) -> int:
    """The window on ``options``, until it closes (``pixelview.viewer.app.run_viewer``)."""
    from .app import run_viewer     # the window toolkit (pyglet, moderngl-window): heavy

    return run_viewer(options, backend=backend)


def run(args) -> int:
    """``pixelview view``: open the window."""
    return open_window(options_from_args(args))


def main(argv=None) -> int:
    """``python -m pixelview.viewer [MODEL] [options]``."""
    return open_window(parse_options(list(sys.argv[1:] if argv is None else argv)))
