"""Screenshots and presets: PNG files that carry their parameters, and JSON presets.

A screenshot is the chain's final image at render resolution (optionally a nearest-neighbour
integer upscale), with ``ChainParams.to_dict()`` as JSON in the PNG text chunk ``pixelview``.
A preset is the same JSON in a ``.json`` file; ``load_preset`` reads either kind.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import os
import sys
from pathlib import Path

import numpy as np

from .errors import LoadError, ParamError
from .image_files import pil, write_image
from .palettes import BUILTIN
from .params import STAGES, ChainParams
from .params_objects import ObjectParams

PNG_KEY = "pixelview"


def screenshot_name(now: _dt.datetime | None = None) -> str:
    now = now or _dt.datetime.now()
    return f"pixelview-{now:%Y%m%d-%H%M%S}-{now.microsecond // 1000:03d}.png"


def save_screenshot(image: np.ndarray, params: ChainParams, directory, scale: int = 1,
                    name: str | None = None) -> Path:
    """Write ``image`` (H x W x 3|4 uint8, row 0 = top) as PNG with the parameters inside, under
    a timestamped name in ``directory``. Returns the path written."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / (name or screenshot_name())
    n = 1
    while path.exists():  # two shots in one millisecond
        path = directory / f"{path.stem.rsplit('~', 1)[0]}~{n}.png"
        n += 1
    return write_png(path, image, params, scale)


def write_png(path, image: np.ndarray, params: ChainParams | None, scale: int = 1,
              extra: dict | None = None, allow_lossy: bool = False) -> Path:
    """Write ``image`` (H x W x 3|4 uint8, row 0 = top) to ``path`` in the format its
    extension names (``export.images``: PNG with the parameters as JSON under the text key
    ``pixelview`` and ``extra`` text chunks, lossless WebP; JPEG only with ``allow_lossy``).
    The file appears whole or not at all (written beside it, then renamed)."""
    return write_image(path, image, params, scale, extra, allow_lossy)


def params_from_png(path, warn=None) -> ChainParams:
    Image = pil()[0]

    try:
        with Image.open(path) as img:
            img.load()
            text = getattr(img, "text", {}) or img.info
            raw = text.get(PNG_KEY)
    except (OSError, ValueError) as e:
        raise LoadError(path, f"not a readable PNG ({e})") from None
    if raw is None:
        raise LoadError(path, f"the PNG has no '{PNG_KEY}' parameters")
    return _from_json(path, raw, warn)


#: Largest preset text read (a preset is about 2 KB; a PNG's text chunk is capped by Pillow).
MAX_PRESET_BYTES = 1 << 20
#: Deepest nesting a preset may have (it uses 3: groups, objects, their fields).
MAX_DEPTH = 6


def _from_json(path, raw: str, warn=None) -> ChainParams:
    """Parameters from preset JSON that may come from anyone (a preset or a PNG found on the
    web): only JSON is parsed (nothing is executed or imported); text over
    :data:`MAX_PRESET_BYTES` or nested deeper than :data:`MAX_DEPTH` is refused; a key pixelview
    does not know is ignored with one warning each (``warn``, default: a
    ``pixelview: warning:`` line on stderr); a value of the wrong type, out of range or not
    finite is an error naming the key; a palette file must lie in the preset's own folder."""
    if len(raw) > MAX_PRESET_BYTES:
        raise LoadError(path, f"preset of {len(raw):,} characters, over the "
                              f"{MAX_PRESET_BYTES:,} limit")
    try:
        tree = json.loads(raw)
    except json.JSONDecodeError as e:
        raise LoadError(path, f"bad JSON: {e}") from None
    except RecursionError:
        raise LoadError(path, "bad JSON: nested too deeply") from None
    if _depth(tree) > MAX_DEPTH:
        raise LoadError(path, f"preset nested deeper than {MAX_DEPTH} levels")
    if not isinstance(tree, dict):
        raise LoadError(path, f"a preset is a JSON object, not {type(tree).__name__}")
    warn = warn or (lambda m: print(f"pixelview: warning: {Path(path).name}: {m}",
                                    file=sys.stderr))
    try:
        clean = _checked(tree, Path(path), warn)
        return ChainParams.from_dict(clean)
    except (ParamError, TypeError, ValueError) as e:
        raise LoadError(path, f"bad parameters: {e}") from None


def _depth(node) -> int:
    """Nesting depth, iteratively (a recursive walk would itself overflow on hostile input)."""
    deepest, stack = 0, [(node, 1)]
    while stack:
        n, d = stack.pop()
        deepest = max(deepest, d)
        if d > MAX_DEPTH:
            break
        if isinstance(n, dict):
            stack.extend((v, d + 1) for v in n.values())
        elif isinstance(n, list):
            stack.extend((v, d + 1) for v in n)
    return deepest


def _checked(tree: dict, path: Path, warn) -> dict:
    out = {}
    for group, values in tree.items():
        if group == "objects":
            if not isinstance(values, dict):
                raise ParamError("'objects' must map object names to settings")
            out[group] = {str(name): _fields(f"objects.{name}", ObjectParams, o, path, warn)
                          for name, o in values.items()}
            continue
        if group not in STAGES:
            warn(f"unknown parameter group {_short(group)} ignored")
            continue
        out[group] = _fields(group, STAGES[group], values, path, warn)
    return out


def _fields(label: str, cls, values, path: Path, warn) -> dict:
    if not isinstance(values, dict):
        raise ParamError(f"{label} must be a mapping of parameters, not "
                         f"{type(values).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    out = {}
    for key, v in values.items():
        f = fields.get(key)
        if f is None:
            warn(f"unknown parameter {label}.{_short(key)} ignored")
            continue
        default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        _check_type(f"{label}.{key}", default, v)
        if key == "palette" and isinstance(v, str):
            v = _palette_beside(f"{label}.{key}", v, path)
        out[key] = v
    return out


def _check_type(name: str, default, v) -> None:
    if isinstance(default, bool):
        ok, want = isinstance(v, bool), "true or false"
    elif isinstance(default, int):
        ok, want = isinstance(v, int) and not isinstance(v, bool), "a whole number"
    elif isinstance(default, float):
        ok, want = isinstance(v, (int, float)) and not isinstance(v, bool), "a number"
    elif isinstance(default, str):
        ok, want = isinstance(v, str) and len(v) <= 4096, "a text (at most 4096 characters)"
    elif isinstance(default, tuple):
        ok, want = isinstance(v, list) and len(v) <= 1024 and all(
            isinstance(x, (int, float, str)) and not isinstance(x, bool) for x in v), \
            "a list of numbers"
    else:
        ok, want = True, ""
    if not ok:
        raise ParamError(f"{name} must be {want}, not {_short(v)}")


def _palette_beside(name: str, spec: str, path: Path) -> str:
    """A palette named in a preset: a built-in name as it is; a file only inside the preset's
    folder or below it (relative to it, or absolute; after following links), made absolute. A preset
    from elsewhere so cannot make pixelview read a file the user did not hand it."""
    if spec.strip().lower() in BUILTIN or spec.strip().lower() in ("", "auto"):
        return spec
    folder = path.resolve().parent
    target = (folder / spec).resolve()
    if "\\" in spec or folder not in target.parents:
        raise ParamError(f"{name} names the file {_short(spec)}: a preset may name only a "
                         "palette file in its own folder (or a built-in palette)")
    return str(target)


def _short(v) -> str:
    s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def save_preset(path, params: ChainParams) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(params.to_dict(), indent=2, sort_keys=True) + "\n",
                    encoding="utf-8")
    return path


def load_preset(path, warn=None) -> ChainParams:
    """Parameters from a ``.json`` preset or from a screenshot PNG (checked as described in
    :func:`_from_json`; ``warn(message)`` receives one line per ignored key)."""
    path = Path(path)
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            head = f.read(8)
    except OSError as e:
        raise LoadError(path, e.strerror or str(e)) from None
    if head.startswith(b"\x89PNG"):
        return params_from_png(path, warn)
    if size > MAX_PRESET_BYTES:
        raise LoadError(path, f"preset of {size:,} bytes, over the {MAX_PRESET_BYTES:,} limit")
    try:
        raw = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise LoadError(path, f"not a preset ({e})") from None
    return _from_json(path, raw, warn)
