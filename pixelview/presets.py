"""Screenshots and presets: PNG files that carry their parameters, and JSON presets.

A screenshot is the chain's final image at render resolution (optionally a nearest-neighbour
integer upscale), with ``ChainParams.to_dict()`` as JSON in the PNG text chunk ``pixelview``.
A preset is the same JSON in a ``.json`` file; ``load_preset`` reads either kind.
"""

from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path

import numpy as np

from .errors import LoadError, ParamError
from .params import ChainParams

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
    from .export.images import write_image

    return write_image(path, image, params, scale, extra, allow_lossy)


def params_from_png(path) -> ChainParams:
    from PIL import Image

    try:
        with Image.open(path) as img:
            img.load()
            text = getattr(img, "text", {}) or img.info
            raw = text.get(PNG_KEY)
    except (OSError, ValueError) as e:
        raise LoadError(path, f"not a readable PNG ({e})") from None
    if raw is None:
        raise LoadError(path, f"the PNG has no '{PNG_KEY}' parameters")
    return _from_json(path, raw)


def _from_json(path, raw: str) -> ChainParams:
    try:
        return ChainParams.from_dict(json.loads(raw))
    except json.JSONDecodeError as e:
        raise LoadError(path, f"bad JSON: {e}") from None
    except (ParamError, TypeError) as e:
        raise LoadError(path, f"bad parameters: {e}") from None


def save_preset(path, params: ChainParams) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(params.to_dict(), indent=2, sort_keys=True) + "\n",
                    encoding="utf-8")
    return path


def load_preset(path) -> ChainParams:
    """Parameters from a ``.json`` preset or from a screenshot PNG."""
    path = Path(path)
    try:
        head = path.open("rb").read(8)
    except OSError as e:
        raise LoadError(path, e.strerror or str(e)) from None
    if head.startswith(b"\x89PNG"):
        return params_from_png(path)
    try:
        raw = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise LoadError(path, f"not a preset ({e})") from None
    return _from_json(path, raw)
