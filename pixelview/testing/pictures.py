"""Helpers of the scripts that make the pictures in docs/images (no GPU here)."""

from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw


def label(img: np.ndarray, text: str) -> np.ndarray:
    """``img`` (H x W x 3 uint8) with ``text`` in a black box at its top-left."""
    im = Image.fromarray(img).convert("RGB")
    d = ImageDraw.Draw(im)
    d.rectangle((0, 0, 8 + 6 * len(text), 14), fill=(0, 0, 0))
    d.text((4, 2), text, fill=(255, 255, 255))
    return np.asarray(im)
