"""Named styles (issue 20; docs/lines.md "Styles"): parameter sets shipped in the package as
ordinary preset files, ``pixelview/style_presets/NAME.json``. A style file holds only the
fields it changes; ``apply_style`` puts them over a base (the defaults, or a ``--preset``), and
the options a user gives go over that (``params_from_args``), so explicit flags always win.

``paper`` is the empty preset: the paper's chain, the default of ``render``, ``stylize`` and
the viewer. ``pixelview sprites`` defaults to ``clean`` (``SPRITES_DEFAULT``): a game
developer asking for sprites expects flat fills and one-pixel lines, not a filtered render.
"""

from __future__ import annotations

import json
from pathlib import Path

from .errors import ParamError
from .params import ChainParams
from .presets import load_preset

STYLE_DIR = Path(__file__).parent / "style_presets"
DEFAULT = "paper"
SPRITES_DEFAULT = "clean"


def names() -> tuple[str, ...]:
    """The shipped styles, sorted."""
    return tuple(sorted(p.stem for p in STYLE_DIR.glob("*.json")))


def style_path(name: str) -> Path:
    known = names()
    if name not in known:
        raise ParamError(f"unknown style {name!r} (known: {', '.join(known)})")
    return STYLE_DIR / f"{name}.json"


def style_changes(name: str) -> dict:
    """The ``{stage: {field: value}}`` a style sets, checked as any preset is
    (presets._from_json: types, ranges, unknown keys)."""
    path = style_path(name)
    load_preset(path, warn=_refuse)          # validation: a bad style file is a packaging bug
    return json.loads(path.read_text(encoding="utf-8"))


def _refuse(message: str) -> None:
    raise ParamError(f"style file: {message}")


def apply_style(name: str, base=None):
    """``base`` (default: the defaults) with style ``name``'s fields over it."""
    base = base if base is not None else ChainParams()
    return base.apply(style_changes(name))


#: the groups a style sets; the others (camera, output, sprites, lod, objects) are the scene's
LOOK = ("lighting", "edge", "pixelate", "dither", "art")


def switch_style(params, name: str):
    """``params`` with its look replaced by style ``name``'s (the look's groups from the
    defaults, then the style), the rest kept, and ``lighting.resolution`` kept (where the
    lighting runs is the machine's choice, docs/viewer.md)."""
    d = ChainParams()
    base = params.replace(**{g: getattr(d, g) for g in LOOK})
    out = apply_style(name, base)
    return out.set("lighting", resolution=params.lighting.resolution)


def matching_style(params) -> str | None:
    """The style whose look ``params`` has (``switch_style`` of it changes nothing), or None."""
    for name in names():
        if switch_style(params, name) == params:
            return name
    return None


def add_argument(parser, default: str | None = None) -> None:
    """``--style NAME`` of a command (``default``: the style used without the option)."""
    parser.add_argument("--style", default=None, metavar="NAME",
                        help=f"a named parameter set ({', '.join(names())}; default: "
                             f"{default or DEFAULT}); explicit options override it "
                             "(docs/lines.md)")
