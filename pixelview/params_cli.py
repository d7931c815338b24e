"""Command-line options generated from the parameter schema (pixelview/params.py).

Every field of every stage becomes one option (its metadata's ``cli`` name, or ``--field-name``),
with the dataclass default shown in the help and the range checked by the dataclass itself, so
the CLI can never disagree with the panel, the shaders or the reference.
"""

from __future__ import annotations

import argparse
import dataclasses

from .errors import ParamError
from .params import STAGES, ChainParams


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr (and exit status 2)."""

    def error(self, message: str):
        self.exit(2, f"pixelview: error: {message} (see '{self.prog} --help')\n")


def option_name(stage: str, f: dataclasses.Field) -> str:
    return f.metadata.get("cli") or "--" + f.name.replace("_", "-")


def _dest(stage: str, f) -> str:
    return f"p__{stage}__{f.name}"


def parse_color(text: str) -> tuple:
    """'r,g,b' (0..1 floats), 'R,G,B' (0..255 integers) or '#rrggbb'."""
    t = text.strip()
    try:
        if t.startswith("#") and len(t) == 7:
            return tuple(int(t[i:i + 2], 16) / 255.0 for i in (1, 3, 5))
        parts = [float(x) for x in t.replace(" ", "").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a colour: {text!r} (use r,g,b or #rrggbb)")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"not a colour: {text!r} (use r,g,b or #rrggbb)")
    if any(p > 1.0 for p in parts):
        parts = [p / 255.0 for p in parts]
    return tuple(parts)


def parse_size(text: str, limit: int | None = None) -> tuple[int, int]:
    """``'WxH'`` -> ``(W, H)``: the one size syntax of every command (``--size``,
    ``--render-size``, ``--window-size``, the stability run). ``limit``: the largest side
    accepted here (else the parameter schema judges the range)."""
    try:
        w, h = (int(v) for v in str(text).lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a size: {text!r} (use WxH, e.g. 1280x720)") \
            from None
    if limit is not None and not (1 <= w <= limit and 1 <= h <= limit):
        raise argparse.ArgumentTypeError(f"size out of range: {text} (1..{limit} a side)")
    return (w, h)


def size_type(limit: int | None = None):
    """``parse_size`` as an argparse ``type`` with a ``limit``."""
    def parse(text: str) -> tuple[int, int]:
        return parse_size(text, limit)
    parse.__name__ = "size"
    return parse


def add_param_arguments(parser: argparse.ArgumentParser, stages=None, skip=()) -> None:
    """One option per parameter, grouped by stage. Defaults are left unset (None) so that
    only the options a user gives override a preset. ``skip``: (stage, field) pairs left out."""
    for stage, cls in STAGES.items():
        if stages is not None and stage not in stages:
            continue
        group = parser.add_argument_group(f"{stage} parameters ({cls.__doc__.splitlines()[0]})")
        for f in dataclasses.fields(cls):
            if (stage, f.name) in skip:
                continue
            m = f.metadata
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            kw: dict = {"dest": _dest(stage, f), "default": None}
            help_ = m.get("doc", "")
            if m.get("lo") is not None and m.get("hi") is not None:
                help_ += f" [{m['lo']:g}..{m['hi']:g}]"
            if isinstance(default, bool):
                kw["action"] = argparse.BooleanOptionalAction
                help_ += f" (default: {'on' if default else 'off'})"
            elif f.name == "size":
                kw.update(type=parse_size, metavar="WxH")
                help_ += f" (default: {default[0]}x{default[1]})"
            elif isinstance(default, tuple):
                kw.update(type=parse_color, metavar="R,G,B")
                help_ += f" (default: {','.join(f'{c:g}' for c in default)})"
            else:
                kw["type"] = type(default)
                if m.get("choices"):
                    kw["choices"] = m["choices"]
                else:
                    kw["metavar"] = "N" if isinstance(default, int) else (
                        "TEXT" if isinstance(default, str) else "X")
                help_ += f" (default: {default})"
            group.add_argument(option_name(stage, f), help=help_.replace("%", "%%"), **kw)


def params_from_args(args: argparse.Namespace, base: ChainParams | None = None) -> ChainParams:
    """``base`` (defaults or a preset) with every option the user gave applied; raises
    ParamError (one line) for a value outside its range or choices."""
    params = base or ChainParams()
    for stage, cls in STAGES.items():
        changes = {}
        for f in dataclasses.fields(cls):
            v = getattr(args, _dest(stage, f), None)
            if v is not None:
                changes[f.name] = v
        if changes:
            try:
                params = params.set(stage, **changes)
            except TypeError as e:
                raise ParamError(str(e)) from None
    return params
