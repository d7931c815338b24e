"""Float64 twins of the fill stages of issue 20 (docs/lines.md; GPU: passes/lines.py,
shaders/fills.frag, composite.frag's LINE_STATE): the hue shift of the
block colours in OKLab, the flat-fill cleanup of orphan blocks, and the line colours of the
composite (fixed per class or sel-out). Colours are sRGB-encoded 0..1; arrays are block grids
(row 0 = texel row 0). OKLab and its inverse are written here once more, independently of
pixelview/color.py and shaders/common/oklab.glsl."""

from __future__ import annotations

import numpy as np

from .color import srgb_decode, srgb_encode
from ..params_art import FLAT_PASSES, HUE_CHROMA
from .lines import N4, line_object

_M1 = np.array([[0.4122214708, 0.5363325363, 0.0514459929],
                [0.2119034982, 0.6806995451, 0.1073969566],
                [0.0883024619, 0.2817188376, 0.6299787005]])
_M2 = np.array([[0.2104542553, 0.7936177850, -0.0040720468],
                [1.9779984951, -2.4285922050, 0.4505937099],
                [0.0259040371, 0.7827717662, -0.8086757660]])


def oklab(lin):
    return np.cbrt(np.maximum(np.asarray(lin, np.float64) @ _M1.T, 0.0)) @ _M2.T


def oklab_inverse(lab):
    """Linear sRGB of OKLab colours (not clamped)."""
    lms = np.asarray(lab, np.float64) @ np.linalg.inv(_M2).T
    return (lms ** 3) @ np.linalg.inv(_M1).T


def _from_lab(lab):
    return srgb_encode(np.clip(oklab_inverse(lab), 0.0, 1.0))




def hue_shift(rgb, art) -> np.ndarray:
    """Blocks darker than ``art.hue_pivot`` (OKLab L) move toward ``shadow_hue``, lighter ones
    toward ``highlight_hue``: (a, b) += hue_shift * HUE_CHROMA * w * (cos h, sin h), with the
    weight w = (pivot - L) / pivot, or (L - pivot) / (1 - pivot), in 0..1. L is kept."""
    lab = oklab(srgb_decode(rgb))
    L = lab[..., 0]
    p = art.hue_pivot
    ws = np.clip((p - L) / p, 0.0, 1.0)
    wh = np.clip((L - p) / (1.0 - p), 0.0, 1.0)
    out = lab.copy()
    for w, hue in ((ws, art.shadow_hue), (wh, art.highlight_hue)):
        h = np.radians(hue)
        out[..., 1] += art.hue_shift * HUE_CHROMA * w * np.cos(h)
        out[..., 2] += art.hue_shift * HUE_CHROMA * w * np.sin(h)
    return _from_lab(out)


def _codes(rgb) -> np.ndarray:
    c = np.floor(np.clip(np.asarray(rgb, np.float64), 0.0, 1.0) * 255.0 + 0.5).astype(np.int64)
    return (c[..., 0] << 16) | (c[..., 1] << 8) | c[..., 2]




def flat_fill(pixelated, index_rgb, line, key, threshold: int,
              passes: int = FLAT_PASSES) -> np.ndarray:
    """``passes`` x ``flat_fill_pass``: a block that takes a neighbour's colour takes its
    index (the plain quantisation of that colour) with it."""
    C, idx = np.asarray(pixelated, np.float64), np.asarray(index_rgb, np.float64)
    for _ in range(passes):
        C, idx = flat_fill_pass(C, idx, line, key, threshold)
    return C


def flat_fill_pass(pixelated, index_rgb, line, key, threshold: int):
    """Orphan cleanup before the dither: a covered, non-line block with fewer than
    ``threshold`` 4-neighbours of its own region (not line) sharing its colour index (the
    plain quantisation ``index_rgb``) takes the pixelated colour of the first such neighbour
    (order N4) whose index is the neighbours' majority; ties: the index nearest to the block's
    own in 8-bit codes (squared), then the first in N4. One pass, every block reading the
    input. Returns the new colours and their indices."""
    C = np.asarray(pixelated, np.float64)
    idx = _codes(index_rgb)
    rgb = np.floor(np.clip(np.asarray(index_rgb, np.float64), 0, 1) * 255 + 0.5)
    out = C.copy()
    out_idx = np.asarray(index_rgb, np.float64).copy()
    H, W = idx.shape
    for y in range(H):
        for x in range(W):
            k = key[y, x]
            if k < 0 or line[y, x]:
                continue
            cand = []
            for dy, dx in N4:
                yy, xx = y + dy, x + dx
                if 0 <= yy < H and 0 <= xx < W and key[yy, xx] == k and not line[yy, xx]:
                    cand.append((yy, xx))
            same = sum(idx[yy, xx] == idx[y, x] for yy, xx in cand)
            if same >= threshold or not cand:
                continue
            best, bscore = None, None
            for yy, xx in cand:
                n = sum(idx[a, b] == idx[yy, xx] for a, b in cand)
                d = float(np.sum((rgb[yy, xx] - rgb[y, x]) ** 2))
                score = (-n, d)
                if bscore is None or score < bscore:
                    best, bscore = (yy, xx), score
            out[y, x] = C[best]
            out_idx[y, x] = index_rgb[best]
    return out, out_idx


def darken(rgb, amount: float) -> np.ndarray:
    """OKLab lightness scaled by 1 - amount, hue and chroma kept (clipped into sRGB)."""
    lab = oklab(srgb_decode(rgb))
    lab[..., 0] *= 1.0 - amount
    return _from_lab(lab)


def snap(rgb, palette=None, levels: int = 6) -> np.ndarray:
    """The nearest palette colour in OKLab (``palette``: n x 3 sRGB), else each channel's
    nearest of ``levels`` evenly spaced 8-bit codes; then 8-bit codes."""
    rgb = np.asarray(rgb, np.float64)
    if palette is not None and len(palette):
        pal = np.asarray(palette, np.float64)
        d = ((oklab(srgb_decode(rgb))[..., None, :] - oklab(srgb_decode(pal))) ** 2).sum(-1)
        rgb = pal[np.argmin(d, axis=-1)]
    else:
        codes = np.floor(np.arange(levels) * 255.0 / (levels - 1) + 0.5)
        c = np.clip(rgb, 0, 1) * 255.0
        rgb = codes[np.argmin(np.abs(c[..., None] - codes), axis=-1)] / 255.0
    return np.floor(np.clip(rgb, 0, 1) * 255.0 + 0.5) / 255.0


def fill_of(line, key, y, x):
    """The fill block a line block (y, x) borders: the first non-line covered 4-neighbour
    (order N4) of its own region, else of any region; None when there is none."""
    H, W = line.shape
    own = [], []
    for dy, dx in N4:
        yy, xx = y + dy, x + dx
        if 0 <= yy < H and 0 <= xx < W and not line[yy, xx] and key[yy, xx] >= 0:
            own[0 if key[yy, xx] == key[y, x] else 1].append((yy, xx))
    return (own[0] or own[1] or [None])[0]


def _code(c) -> tuple:
    return tuple(int(v) for v in np.floor(np.clip(np.asarray(c, np.float64), 0, 1) * 255 + 0.5))


def _darkness(code: tuple) -> tuple:
    """Sort key of an 8-bit colour, darkest first: integer Rec. 709 luma, then the codes."""
    return (2126 * code[0] + 7152 * code[1] + 722 * code[2],) + code


def uniform_runs(colors: dict) -> dict:
    """Sel-out along a line (docs/lines.md): ``colors`` {(y, x): rgb} of the line blocks. A line
    block none of whose line 4-neighbours shares its colour (8-bit codes) takes the colour of
    the first line 4-neighbour (order N4) that keeps its own (another of its line 4-neighbours
    shares it); where none does, the darkest colour among it and its line 4-neighbours
    (integer luma, then the codes). Every block reads the colours before the rule."""
    codes = {q: _code(c) for q, c in colors.items()}

    def nbrs(y, x):
        return [(y + dy, x + dx) for dy, dx in N4 if (y + dy, x + dx) in codes]

    out = dict(colors)
    for (y, x), c in codes.items():
        nb = nbrs(y, x)
        if not nb or any(codes[q] == c for q in nb):
            continue
        keep = [q for q in nb if any(codes[r] == codes[q] for r in nbrs(*q) if r != (y, x))]
        q = keep[0] if keep else min(nb + [(y, x)], key=lambda q: _darkness(codes[q]))
        out[(y, x)] = colors[q]
    return out


def composite_blocks(dithered, state, key, art, outline_color, palette=None,
                     levels: int = 6, objects=None) -> np.ndarray:
    """The blocks of the line composite (nby x nbx x 4, sRGB + alpha): line blocks in their
    class colour (``art.outer_color`` / ``inner_color``, else ``outline_color``) or sel-out
    (the bordering fill darkened, then one colour along a run: ``uniform_runs``), and then,
    where their object (``line_object``) has its own ``outline_color`` in ``objects``
    ({id: ObjectParams}), that colour; alpha 1; a block the thinning removed into another
    region shows that side's block; others their dithered colour."""
    D = np.asarray(dithered, np.float64)
    line, outer, take = state["line"], state["outer"], state["take"]
    out = D.copy()
    H, W = line.shape
    oc = np.asarray(art.outer_color or outline_color, np.float64)
    ic = np.asarray(art.inner_color or outline_color, np.float64)
    colors = {}
    for y in range(H):
        for x in range(W):
            if take[y, x] >= 0:
                dy, dx = N4[take[y, x]]
                out[y, x] = D[y + dy, x + dx]
            if not line[y, x]:
                continue
            c = oc if outer[y, x] else ic
            if art.line_color == "selout":
                f = fill_of(line, key, y, x)
                if f is not None:
                    c = snap(darken(D[f][:3], art.selout_darken), palette, levels)
            colors[(y, x)] = c
    if art.line_color == "selout":
        colors = uniform_runs(colors)
    for (y, x), c in colors.items():
        o = objects.get(line_object(key, y, x)) if objects else None
        if o is not None and o.outline_color:
            c = np.asarray(o.outline_color, np.float64)
        out[y, x, :3] = c
        out[y, x, 3] = 1.0
    return out
