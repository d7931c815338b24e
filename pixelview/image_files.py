"""Image files by extension, written whole or not at all (docs/sprites.md, "Output formats").

``.png`` (the parameters in a text chunk) and ``.webp`` (lossless) are written; ``.jpg`` /
``.jpeg`` only when asked for explicitly (``allow_lossy``): lossy compression smears pixel art
(block edges ring, palette colours drift), so a JPEG is never what a default gives. Any other
extension is an error before anything renders.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

from .errors import ParamError

PNG_KEY = "pixelview"
FORMATS = {".png": "PNG", ".webp": "WEBP", ".jpg": "JPEG", ".jpeg": "JPEG"}
LOSSY = (".jpg", ".jpeg")
LOSSY_REASON = "lossy compression smears pixel art"


def image_format(path, allow_lossy: bool = False) -> str:
    """Pillow's format name for ``path``'s extension, or ParamError with the reason."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise ParamError(f"{Path(path).name}: cannot write '{ext or 'no extension'}' images "
                         f"(use .png or .webp; .jpg with --lossy)")
    if ext in LOSSY and not allow_lossy:
        raise ParamError(f"{Path(path).name}: refusing JPEG: {LOSSY_REASON} "
                         "(use .png or lossless .webp, or pass --lossy to write it anyway)")
    return FORMATS[ext]


def check_output_folder(path, folder: bool = False) -> Path:
    """The folder ``path`` is written into exists and is writable, else ParamError (checked
    before anything renders). ``folder``: ``path`` is itself a folder to fill, made if its
    parent exists."""
    path = Path(path)
    where = path if folder else path.parent
    probe = where.parent if folder and not where.exists() else where
    if not probe.exists():
        raise ParamError(f"{probe}: the output folder does not exist")
    if not probe.is_dir() or where.exists() and not where.is_dir():
        raise ParamError(f"{where if where.exists() else probe}: the output folder is not a "
                         "folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ParamError(f"{probe}: the output folder is not writable")
    try:                 # the real test (root passes os.access; /proc, a read-only mount...)
        if folder and not where.exists():
            where.mkdir()
        fd, name = tempfile.mkstemp(prefix=".pixelview-probe-", dir=where)
        os.close(fd)
        os.unlink(name)
    except OSError as e:
        raise ParamError(f"{where}: the output folder is not writable "
                         f"({e.strerror or e})") from None
    return where


@contextlib.contextmanager
def atomic(path):
    """Yield a temporary name beside ``path``; on success it is renamed to ``path``, on any
    error removed, so ``path`` appears whole or not at all."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_bytes(path, data: bytes) -> Path:
    with atomic(path) as tmp:
        Path(tmp).write_bytes(data)
    return Path(path)


def write_text(path, text: str) -> Path:
    return write_bytes(path, text.encode("utf-8"))


def upscale(image: np.ndarray, scale: int) -> np.ndarray:
    if scale < 1 or int(scale) != scale:
        raise ParamError(f"scale must be a positive integer, not {scale!r}")
    if scale == 1:
        return image
    return np.repeat(np.repeat(image, scale, axis=0), scale, axis=1)


def pil():
    """Pillow, imported on the first image file read or written (every reader and writer of
    one takes it from here): the ``PIL.Image`` module and ``PngInfo`` (PNG text chunks)."""
    from PIL import Image, PngImagePlugin  # heavy: PIL (~50 ms; parsing a command needs none)
    return Image, PngImagePlugin.PngInfo


def write_image(path, image: np.ndarray, params=None, scale: int = 1,
                extra: dict | None = None, allow_lossy: bool = False) -> Path:
    """Write ``image`` (H x W x 3|4 uint8, row 0 = top) in the format of ``path``'s
    extension. PNG carries ``params`` as JSON under the text key ``pixelview`` (and ``extra``
    text chunks); WebP is lossless (exact colours, also under alpha 0) without the parameters;
    JPEG (``allow_lossy``) drops alpha."""
    Image, PngInfo = pil()
    fmt = image_format(path, allow_lossy)
    img = Image.fromarray(np.ascontiguousarray(upscale(image, scale)))
    kw: dict = {}
    if fmt == "PNG":
        info = PngInfo()
        if params is not None:
            info.add_text(PNG_KEY, json.dumps(params.to_dict(), sort_keys=True))
        for k, v in (extra or {}).items():
            info.add_text(k, v)
        info.add_text("Software", "pixelview")
        kw["pnginfo"] = info
    elif fmt == "WEBP":
        kw.update(lossless=True, quality=100, method=4, exact=True)
    else:
        img = img.convert("RGB")
        kw.update(quality=95, subsampling=0)
    with atomic(path) as tmp:
        img.save(tmp, format=fmt, **kw)
    return Path(path)
