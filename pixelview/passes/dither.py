"""Stage 9: ordered dither on the block grid (paper 3.3, eq. 9-11).

The block colour is quantised to 8-bit codes first; for levels, every decision then comes from a
256-entry table computed here in float64 (``level_table``), which makes the GPU bit-exact against
the reference. Palettes go to the shader as a small texture (sRGB and linear rows).
"""

from __future__ import annotations

import numpy as np

from ..color import oklab, srgb_decode
from ..palettes import load_palette
from ..params import DitherParams
from ..chain.steps import DitherStep
from .base import Pass, Target
from .outputs import Output, read_unorm_rgb


PAIR_K = 8   # candidates of the palette rule 'pair' (docs/algorithm.md, stage 9)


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
    span = srgb_decode(hi) - srgb_decode(lo)
    f = np.where(on_level, 0.0, (srgb_decode(q / 255.0) - srgb_decode(lo))
                 / np.where(on_level, 1.0, span))
    k = np.floor(64.0 * f + 0.5)
    nearest = np.where(f > 0.5, hi, lo)
    return np.stack([lo, hi, k, nearest], axis=1).astype(np.float32)


class Ditherer(Pass):
    """The dither's drawing primitive (``draw``) and its tables (``prepare``): the dither step
    (``DitherPass``), each object palette's dither (``PaletteSelectPass``) and the flat fill's
    colour indices (``FillsPass``) draw with one each."""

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

    def _ensure_palette(self, spec, colors: np.ndarray | None = None) -> None:
        """``spec``: a palette name or file ('' for levels); ``colors`` (n x 3 sRGB) overrides
        it (the frame's fitted palette: an 'auto' one has no other)."""
        if colors is None and spec == "auto":
            raise ValueError("the 'auto' palette needs its colours (palette=)")
        key = spec if colors is None else ("colors", np.asarray(colors, np.float64).tobytes())
        if key == self._palette_key:
            return
        if self.palette_tex is not None:
            self.res.release(self.palette_tex)
            self.palette_tex = None
        self.palette = None
        pal = None
        if colors is not None:
            pal = np.asarray(colors, np.float64).reshape(-1, 3)
        elif spec:
            pal = np.asarray(load_palette(spec), np.float64)
        if pal is not None:
            lin = srgb_decode(pal)
            rows = np.stack([pal, lin, oklab(lin)]).astype(np.float32)      # 3 x n x 3
            rgba = np.concatenate([rows, np.ones(rows.shape[:2] + (1,), np.float32)], axis=2)
            self.palette_tex = self.res.texture((pal.shape[0], 3), 4, "f4", data=rgba.tobytes())
            self.palette = pal
        self._palette_key = key

    def prepare(self, params: DitherParams, palette: np.ndarray | None = None):
        """The level table and the palette texture of ``params`` (``palette``: the frame's
        'auto' colours), made or kept: (lut, palette texture or None, palette size); the
        flat fill's colour indices read them (passes/lines.py)."""
        self._ensure_lut(params.levels)
        self._ensure_palette(params.palette, palette)
        n = 0 if self.palette is None else int(self.palette.shape[0])
        return self.lut, self.palette_tex, n

    def draw(self, block: "moderngl.Texture", params: DitherParams,  # noqa: F821
             thresholds=None, edge_class=None, highlight: float = 0.0,
             palette: np.ndarray | None = None, objects=None):
        """``thresholds``: per-block matrix entries (dither anchors); ``edge_class``: the
        geometry outline classes (g = highlight block), used when ``highlight > 0``;
        ``palette``: explicit colours (n x 3 sRGB: the frame's fitted palette, which an
        'auto' palette needs), else ``params.palette``."""
        self._ensure_lut(params.levels)
        self._ensure_palette(params.palette, palette)
        self.out.ensure(block.size)
        has_pal = self.palette is not None
        defines = {self.MODES[params.mode]: True, "PALETTE": has_pal,
                   "PAIR_RULE": has_pal and params.palette_rule == "pair",
                   "PAIR_K": PAIR_K if has_pal and params.palette_rule == "pair" else None,
                   "THRESHOLD_MAP": thresholds is not None,
                   "HIGHLIGHT": edge_class is not None and highlight > 0.0,
                   "DITHER_SIZE": int(params.dither_size),
                   "OBJECT_DITHER": objects is not None}
        tex = {"u_block": block, "u_lut": self.lut}
        uni = {"u_X": params.X,
               "u_strength": params.strength, "u_levels": params.levels,
               "u_hue_penalty": params.hue_penalty, "u_highlight": float(highlight)}
        if thresholds is not None:
            tex["u_thresholds"] = thresholds
        if defines["HIGHLIGHT"]:
            tex["u_edge_class"] = edge_class
        if self.palette is not None:
            tex["u_palette"] = self.palette_tex
            uni["u_palette_size"] = int(self.palette.shape[0])
        if objects is not None:       # an object with dither off (docs/objects.md)
            objects.bind(tex, uni)
        self.fullscreen("dither.frag", defines).draw(self.out.fbo, tex, uni)
        return self.out.texture



class DitherPass:
    """The dither step: the block colours dithered with this frame's anchor thresholds,
    geometry outline highlights and fitted palette where they ran."""

    outputs = (Output("dithered", read_unorm_rgb),)

    def __init__(self, gpu) -> None:
        self.ditherer = Ditherer(gpu)     # also the flat fill's tables (passes/lines.py)
        self.passes = (self.ditherer,)

    @property
    def palette(self) -> np.ndarray | None:
        """The palette of the last frame (n x 3 sRGB; None: levels)."""
        return self.ditherer.palette

    def run(self, step: DitherStep, ctx) -> None:
        d = self.ditherer
        ctx.keep("dithered", d.draw(
            ctx.get("pixelated"), ctx.params.dither, thresholds=ctx.get("dither_index"),
            edge_class=ctx.get("geometry_outline"), highlight=ctx.params.pixelate.highlight,
            palette=ctx.palette, objects=ctx.objects if step.object_dither else None))
        ctx.frame.palette = d.palette
        if d.palette is not None:       # for the line stage's sel-out (composite)
            ctx.put("palette", d.palette_tex)
            ctx.palette_size = int(d.palette.shape[0])
        ctx.tick("dither")

    def release(self) -> None:
        self.ditherer.release()
