"""Colour conventions of the chain (``docs/algorithm.md``, Conventions and Stage 2).

The lighting computes linear radiance; the post chain works on the display image, encoded with
the IEC 61966-2-1 (sRGB) piecewise curve. ``LUMA`` holds the eye-sensitivity weights read into
the paper's garbled eq. (9): Rec. 601 luma (0.299, 0.587, 0.114).
"""

from __future__ import annotations

import numpy as np

#: eq. (9) decision: Rec. 601 luma weights for R, G, B.
LUMA = (0.299, 0.587, 0.114)


def srgb_encode(x) -> np.ndarray:
    """Linear 0..1 -> sRGB-encoded 0..1 (IEC 61966-2-1): ``12.92 x`` for ``x <= 0.0031308``,
    else ``1.055 x^(1/2.4) - 0.055``. Values below 0 are treated as 0 (the power is undefined
    there); values above 1 follow the curve (the chain clamps before encoding)."""
    x = np.asarray(x, dtype=np.float64)
    xp = np.maximum(x, 0.0)
    return np.where(xp <= 0.0031308, 12.92 * xp, 1.055 * np.power(xp, 1.0 / 2.4) - 0.055)


def srgb_decode(x) -> np.ndarray:
    """sRGB-encoded 0..1 -> linear 0..1 (IEC 61966-2-1): ``x / 12.92`` for ``x <= 0.04045``,
    else ``((x + 0.055) / 1.055)^2.4``. Values below 0 are treated as 0."""
    x = np.asarray(x, dtype=np.float64)
    xp = np.maximum(x, 0.0)
    return np.where(xp <= 0.04045, xp / 12.92, np.power((xp + 0.055) / 1.055, 2.4))


def display_image(lit, coverage=None, background=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Stage 2: the 8-bit display image, ``C = floor(255 srgb_encode(clamp(lit, 0, 1)) + 0.5) /
    255`` where geometry covers the pixel, the codes of ``background`` (sRGB) elsewhere. ``lit``
    is H x W x 3 linear radiance; ``coverage`` an H x W bool mask (None = everywhere)."""
    lit = np.asarray(lit, dtype=np.float64)
    C = srgb_encode(np.clip(lit, 0.0, 1.0))
    if coverage is not None:
        cov = np.asarray(coverage, dtype=bool)
        C = np.where(cov[..., None], C, np.asarray(background, dtype=np.float64))
    return np.floor(np.clip(C, 0.0, 1.0) * 255.0 + 0.5) / 255.0
