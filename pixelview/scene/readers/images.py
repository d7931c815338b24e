"""Texture decoding with limits checked before any pixel is decoded.

An image header can claim any size (a 100-byte PNG can say 60000 x 60000). Pillow reads only the
header on ``Image.open``; the size is checked against :data:`MAX_SIDE`, :data:`MAX_PIXELS` and the
per-file budget :data:`MAX_TOTAL_PIXELS` before ``load()`` allocates anything. A texture that fails
a check or does not decode is skipped with a warning: the mesh renders untextured.
"""

from __future__ import annotations

import io
import warnings

import numpy as np

#: Largest texture side accepted (the GL_MAX_TEXTURE_SIZE of current desktop GPUs).
MAX_SIDE = 16384
#: Largest texture accepted, in pixels (64 Mpx = 256 MiB as RGBA8): the default of
#: ``LoadLimits.texture_mpx``, which a model load uses.
MAX_PIXELS = 64 * 1024 * 1024
#: Total texture pixels one model file may decode (1 GiB as RGBA8).
MAX_TOTAL_PIXELS = 256 * 1024 * 1024
#: Image formats handed to Pillow; anything else is not attempted.
FORMATS = ("PNG", "JPEG", "WEBP", "BMP", "TGA", "GIF", "TIFF", "PPM")


def decode_texture(data: bytes, what: str, ctx) -> np.ndarray | None:
    """``data`` decoded to an H x W x 4 uint8 array (sRGB as stored, row 0 = top), or None with
    a warning in ``ctx`` naming ``what`` (e.g. ``"image 0 'wood.png'"``)."""
    from PIL import Image  # heavy: PIL

    if not data:
        ctx.warn(f"{what}: empty image, rendered untextured")
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            im = Image.open(io.BytesIO(data), formats=FORMATS)
            w, h = im.size
            if w <= 0 or h <= 0:
                ctx.warn(f"{what}: image has no pixels, rendered untextured")
                return None
            lim = getattr(ctx, "limits", None)
            max_px = lim.texture_pixels if lim else MAX_PIXELS
            max_total = lim.total_texture_pixels if lim else MAX_TOTAL_PIXELS
            if w > MAX_SIDE or h > MAX_SIDE or w * h > max_px:
                ctx.warn(f"{what}: image header claims {w}x{h} pixels, over the limit "
                         f"({MAX_SIDE} per side, {max_px // 2**20} Mpx: --max-texture-mpx "
                         "raises it); not decoded, rendered untextured")
                return None
            if ctx.texture_pixels + w * h > max_total:
                ctx.warn(f"{what}: texture budget of {max_total // 2**20} Mpx per file "
                         "used up (--max-texture-mpx raises it); not decoded, rendered "
                         "untextured")
                return None
            ctx.texture_pixels += w * h
            im.load()
            arr = _to_rgba8(im)
    except Image.DecompressionBombError:
        # Pillow refuses headers over 2 x Image.MAX_IMAGE_PIXELS itself, before any decoding
        ctx.warn(f"{what}: image header claims over {2 * (Image.MAX_IMAGE_PIXELS or 0) // 10**6}"
                 " Mpx (a decompression bomb); not decoded, rendered untextured")
        return None
    except Exception as e:  # Pillow raises many types on corrupt data
        msg = " ".join(str(e).split())[:120]
        ctx.warn(f"{what}: cannot decode image ({type(e).__name__}: {msg}), rendered untextured")
        return None
    if arr.shape[0] != h or arr.shape[1] != w:
        ctx.warn(f"{what}: decoded size differs from header, rendered untextured")
        return None
    return arr


def _to_rgba8(im) -> np.ndarray:
    if im.mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        a = np.asarray(im).astype(np.float64)
        top = 65535.0 if im.mode.startswith("I;16") or a.max(initial=0) > 255 else 255.0
        g = np.clip(np.rint(a * (255.0 / top)), 0, 255).astype(np.uint8)
        return np.ascontiguousarray(np.dstack([g, g, g, np.full_like(g, 255)]))
    if im.mode == "F":
        g = np.clip(np.rint(np.nan_to_num(np.asarray(im)) * 255.0), 0, 255).astype(np.uint8)
        return np.ascontiguousarray(np.dstack([g, g, g, np.full_like(g, 255)]))
    if im.mode != "RGBA":
        im = im.convert("RGBA")
    return np.ascontiguousarray(np.asarray(im, dtype=np.uint8))
