"""The numeric conventions below everything, written once: the sRGB curve, OKLab, 8-bit codes
and the block grid (``docs/algorithm.md``, Conventions).

Production code converts colours only through these functions (the GLSL twins are
``shaders/common/srgb.glsl`` and the 8-bit code LUT of ``GPU.srgb_decode_lut``). The float64
reference (``pixelview/reference/color.py``, ``reference/palette_rule.py``) keeps its own,
independent versions, so that a slip here shows up in the parity tests.
"""

from __future__ import annotations

import numpy as np

#: OKLab (Ottosson 2020): linear sRGB -> LMS, and cube-rooted LMS -> Lab
_LMS = np.array([[0.4122214708, 0.5363325363, 0.0514459929],
                 [0.2119034982, 0.6806995451, 0.1073969566],
                 [0.0883024619, 0.2817188376, 0.6299787005]])
_LAB = np.array([[0.2104542553, 0.7936177850, -0.0040720468],
                 [1.9779984951, -2.4285922050, 0.4505937099],
                 [0.0259040371, 0.7827717662, -0.8086757660]])


def srgb_decode(c) -> np.ndarray:
    """sRGB-encoded -> linear (IEC 61966-2-1), float64, the input clamped to 0..1 first:
    ``c / 12.92`` for ``c <= 0.04045``, else ``((c + 0.055) / 1.055)^2.4``."""
    c = np.clip(np.asarray(c, np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def srgb_encode(x) -> np.ndarray:
    """Linear -> sRGB-encoded (IEC 61966-2-1), float64, the input clamped to 0..1 first:
    ``12.92 x`` for ``x <= 0.0031308``, else ``1.055 x^(1/2.4) - 0.055``."""
    x = np.clip(np.asarray(x, np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def oklab(lin) -> np.ndarray:
    """OKLab of linear sRGB colours (... x 3), float64."""
    lin = np.asarray(lin, dtype=np.float64)
    return np.cbrt(np.maximum(lin @ _LMS.T, 0.0)) @ _LAB.T


def to_codes(x, dtype=np.uint8) -> np.ndarray:
    """0..1 values -> 8-bit codes ``floor(255 clamp(x, 0, 1) + 0.5)`` (round half up, as the
    GPU's unorm conversion and the chain's display image round), as ``dtype``. Float input is
    rounded in its own precision (float32 stays float32), other input in float64."""
    x = np.asarray(x)
    if x.dtype.kind != "f":
        x = x.astype(np.float64)
    return np.floor(np.clip(x, 0.0, 1.0) * 255.0 + 0.5).astype(dtype)


def blocks_along(n: int, P: int) -> int:
    """Blocks of ``P`` pixels covering ``n`` pixels: ceil(n / P) (a partial block at the end)."""
    return -(-int(n) // int(P))


def block_grid(size, P: int) -> tuple[int, int]:
    """ceil(W/P) x ceil(H/P) of a ``(W, H)`` frame: partial blocks at the right and bottom."""
    return (blocks_along(size[0], P), blocks_along(size[1], P))


def block_centres(W: int, H: int, P: int, block_gbuffer: bool = False):
    """Centre pixel columns (nbx,) and rows (nby,) of the block grid, clamped into the frame
    (the centre sample of a partial block); a block-resolution G-buffer samples ``b P + P // 2``
    unclamped (``Camera.raster_proj``)."""
    nbx, nby = block_grid((W, H), P)
    cx, cy = np.arange(nbx) * P + P // 2, np.arange(nby) * P + P // 2
    if not block_gbuffer:
        cx, cy = np.minimum(cx, W - 1), np.minimum(cy, H - 1)
    return cx, cy
