"""Stage 9: ordered dither on the block grid (paper 3.3, eq. 9-11).

The block colour is quantised to 8-bit codes first; for levels, every decision then comes from a
256-entry table computed here in float64 (``level_table``), which makes the GPU bit-exact against
the reference. Palettes go to the shader as a small texture (sRGB and linear rows).
"""

from __future__ import annotations

import numpy as np

from ..params import DitherParams
from .base import Pass, Target


def _decode(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def level_table(levels: int) -> np.ndarray:
    """256 x 4 float32: for each 8-bit code ``q``, (lo, hi, k, nearest) of docs/algorithm.md
    stage 9, computed in float64.

    Levels are ``j / (L - 1)``, evenly spaced in sRGB codes; the lower level of ``q`` is
    ``j = q (L - 1) // 255`` (integers), ``f`` the position of ``q / 255`` between ``lo`` and
    ``hi`` in linear light (0 on a level), ``k = floor(64 f + 0.5)``, and ``nearest`` is ``hi``
    where ``f > 0.5``, else ``lo``.
    """
    n = levels - 1
    q = np.arange(256, dtype=np.int64)
    j = (q * n) // 255
    on_level = (q * n) % 255 == 0
    lo = j / n
    hi = np.minimum(j + 1, n) / n
    span = _decode(hi) - _decode(lo)
    f = np.where(on_level, 0.0, (_decode(q / 255.0) - _decode(lo)) / np.where(on_level, 1.0, span))
    k = np.floor(64.0 * f + 0.5)
    nearest = np.where(f > 0.5, hi, lo)
    return np.stack([lo, hi, k, nearest], axis=1).astype(np.float32)


class DitherPass(Pass):
    name = "dither"
    MODES = {"bayer": "MODE_BAYER", "none": "MODE_NONE", "paper": "MODE_PAPER"}

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 4, "f1")
        self.lut = None
        self._lut_levels = None
        self.palette_tex = None
        self._palette_key = None
        self.palette: np.ndarray | None = None

    def _ensure_lut(self, levels: int) -> None:
        if self._lut_levels == levels:
            return
        data = level_table(levels)
        if self.lut is None:
            self.lut = self.res.texture((256, 1), 4, "f4")
        self.lut.write(data.tobytes())
        self._lut_levels = levels

    def _ensure_palette(self, spec: str) -> None:
        if spec == self._palette_key:
            return
        if self.palette_tex is not None:
            self.res.release(self.palette_tex)
            self.palette_tex = None
        self.palette = None
        if spec:
            from ..palettes import load_palette
            pal = np.asarray(load_palette(spec), np.float64)
            rows = np.stack([pal, _decode(pal)]).astype(np.float32)       # 2 x n x 3
            rgba = np.concatenate([rows, np.ones(rows.shape[:2] + (1,), np.float32)], axis=2)
            self.palette_tex = self.res.texture((pal.shape[0], 2), 4, "f4", data=rgba.tobytes())
            self.palette = pal
        self._palette_key = spec

    def render(self, block: "moderngl.Texture", params: DitherParams):  # noqa: F821
        self._ensure_lut(params.levels)
        self._ensure_palette(params.palette)
        self.out.ensure(block.size)
        defines = {self.MODES[params.mode]: True, "PALETTE": self.palette is not None,
                   "DITHER_SIZE": int(params.dither_size)}
        tex = {"u_block": block, "u_lut": self.lut}
        uni = {"u_X": params.X,
               "u_strength": params.strength, "u_levels": params.levels}
        if self.palette is not None:
            tex["u_palette"] = self.palette_tex
            uni["u_palette_size"] = int(self.palette.shape[0])
        self.fullscreen("dither.frag", defines).draw(self.out.fbo, tex, uni)
        return self.out.texture
