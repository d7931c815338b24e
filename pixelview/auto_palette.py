"""The 'auto' palette (``dither.palette = 'auto'``): ``dither.auto_colors`` colours fitted to a
frame's block colours (``docs/algorithm.md``, "Automatic palette").

Deterministic: the 8-bit codes of the covered blocks, counted; if there are no more distinct
codes than colours asked for, they are the palette (so a frame that already fits is not dithered
at all). Otherwise median cut in OKLab (the box with the largest weighted squared error is split
at the weighted median of its widest axis) and then ``KMEANS_STEPS`` Lloyd iterations in OKLab,
each cluster's colour being its weighted mean in linear light (the light its blocks emit). The
result is rounded to 8-bit codes, duplicates merged, ordered by OKLab lightness.
"""

from __future__ import annotations

import numpy as np

from .color import oklab, srgb_decode, srgb_encode, to_codes
from .image_files import write_text
from .gpu.context import read_texture

KMEANS_STEPS = 8


def _codes(colors, weights=None):
    c = to_codes(np.asarray(colors, np.float64).reshape(-1, 3), np.int64)
    w = np.ones(len(c)) if weights is None else np.asarray(weights, np.float64).reshape(-1)
    key = (c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]
    uk, inv = np.unique(key, return_inverse=True)
    counts = np.bincount(inv, weights=w)
    codes = np.stack([(uk >> 16) & 255, (uk >> 8) & 255, uk & 255], axis=1)
    keep = counts > 0
    return codes[keep], counts[keep]


def _order(codes: np.ndarray) -> np.ndarray:
    lab = oklab(srgb_decode(codes / 255.0))
    idx = np.lexsort((codes[:, 2], codes[:, 1], codes[:, 0], lab[:, 0]))
    return codes[idx] / 255.0


def auto_palette(colors, n: int, weights=None) -> np.ndarray:
    """``n`` (or fewer) sRGB colours (k x 3 float64, 8-bit values) for the sRGB ``colors``
    (... x 3, 0..1), each weighted by ``weights`` (default 1)."""
    n = int(n)
    if n < 1:
        raise ValueError("an automatic palette needs at least one colour")
    codes, w = _codes(colors, weights)
    if len(codes) == 0:
        return np.zeros((1, 3))
    if len(codes) <= n:
        return _order(codes)
    lin = srgb_decode(codes / 255.0)
    lab = oklab(lin)
    # median cut: boxes of indices
    boxes = [np.arange(len(codes))]

    def sse(ix):
        ww = w[ix]
        m = (lab[ix] * ww[:, None]).sum(0) / ww.sum()
        return float((ww[:, None] * (lab[ix] - m) ** 2).sum())

    errs = [sse(boxes[0])]
    while len(boxes) < n:
        order = np.argsort(errs, kind="stable")[::-1]
        split = None
        for bi in order:
            if len(boxes[bi]) > 1 and errs[bi] > 0:
                split = bi
                break
        if split is None:
            break
        ix = boxes.pop(split)
        errs.pop(split)
        pts, ww = lab[ix], w[ix]
        m = (pts * ww[:, None]).sum(0) / ww.sum()
        axis = int(np.argmax((ww[:, None] * (pts - m) ** 2).sum(0)))
        srt = ix[np.argsort(pts[:, axis], kind="stable")]
        cw = np.cumsum(w[srt])
        cut = int(np.searchsorted(cw, cw[-1] / 2.0))
        cut = min(max(cut, 1), len(srt) - 1)
        for part in (srt[:cut], srt[cut:]):
            boxes.append(part)
            errs.append(sse(part))
    centres_lin = np.array([(lin[b] * w[b, None]).sum(0) / w[b].sum() for b in boxes])
    for _ in range(KMEANS_STEPS):
        cl = oklab(centres_lin)
        d = ((lab[:, None, :] - cl[None, :, :]) ** 2).sum(-1)
        lab_of = np.argmin(d, axis=1)
        new = centres_lin.copy()
        for k in range(len(centres_lin)):
            m = lab_of == k
            if m.any():
                new[k] = (lin[m] * w[m, None]).sum(0) / w[m].sum()
        if np.array_equal(new, centres_lin):
            break
        centres_lin = new
    out = to_codes(srgb_encode(centres_lin), np.int64)
    out = np.unique(out, axis=0)
    return _order(out)


def write_hex(path, palette) -> None:
    """A Lospec ``.hex`` file (one RRGGBB a line) of an sRGB palette."""
    codes = to_codes(palette, int)
    write_text(path, "".join(f"{r:02x}{g:02x}{b:02x}\n" for r, g, b in codes))


def covered_colors(blocks, cover=None, threshold: float = 0.0) -> np.ndarray:
    """The sRGB colours (n x 3, 0..1, float64) of the covered blocks of a block-colour image
    (``pixelated``: H x W x RGBA, 0..1), the colours an auto palette is fitted to. The coverage
    rule is the caller's: a block is covered where the alpha of ``cover`` (an RGBA image at
    least as large, cut to the blocks' size; None: the blocks' own alpha) is above
    ``threshold``. A frame's palette (the chain's step, the viewer's "freeze palette") takes
    the blocks' own alpha > 0; a sprite sheet's the alpha of ``final_blocks`` > 0.5, the blocks
    its sprites show."""
    blocks = np.asarray(blocks).astype(np.float64)
    h, w = blocks.shape[:2]
    alpha = blocks[..., 3] if cover is None else np.asarray(cover)[:h, :w, 3]
    return blocks[..., :3][alpha > threshold]


def covered_blocks(texture) -> np.ndarray:
    """:func:`covered_colors` of a block-colour texture (``pixelated``: RGBA, float or 8-bit
    codes) read back from the GPU, covered where its own alpha > 0."""
    blocks = read_texture(texture).astype(np.float64)
    if texture.dtype == "f1":
        blocks /= 255.0
    return covered_colors(blocks)


class AutoPaletteStage:
    """The 'auto' palette step: fitted to this frame's covered blocks, for the dither after it
    (``ctx.palette``)."""

    def run(self, step, ctx) -> None:
        ctx.palette = auto_palette(covered_blocks(ctx.get("pixelated")), step.colors)
        ctx.tick("auto_palette")
