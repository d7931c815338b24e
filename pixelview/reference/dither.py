"""Stage 9 of ``docs/algorithm.md``: ordered dither on the block grid (paper 3.3; eq. 9, 10, 11).

The input block colour is first quantised to 8-bit sRGB codes (``q = floor(255 C + 0.5)``), so
the dither is a function of codes: ``level_tables`` gives, per code, the lower level and the
count ``k`` that the GPU can use as a lookup table to be bit-exact.
"""

from __future__ import annotations

import numpy as np

from ..palettes import load_palette
from ..params import DitherParams
from .color import LUMA, srgb_decode, srgb_encode
from .palette_rule import pair_pick

#: eq. (10) exactly as printed: Bayer's 8x8 matrix plus one (entries 1..64), row = y mod 8.
BAYER_PAPER = np.array([
    [1, 49, 13, 61, 4, 52, 16, 64],
    [33, 17, 45, 29, 36, 20, 48, 32],
    [9, 57, 5, 53, 12, 60, 8, 56],
    [41, 25, 37, 21, 44, 28, 40, 24],
    [3, 51, 15, 63, 2, 50, 14, 62],
    [35, 19, 47, 31, 34, 18, 46, 30],
    [11, 59, 7, 55, 10, 58, 6, 54],
    [43, 27, 39, 23, 42, 26, 38, 22],
], dtype=np.int64)

_W = np.asarray(LUMA, dtype=np.float64)
#: squared (eq. 9-weighted, linear) distances closer than this to the nearest segment's tie
SEGMENT_TIE = 1e-6
_CHUNK = 4096


def quantize8(C) -> np.ndarray:
    """8-bit sRGB codes ``floor(255 C + 0.5)``, C clamped to 0..1 (int64)."""
    c = np.clip(np.asarray(C, dtype=np.float64), 0.0, 1.0)
    return np.floor(255.0 * c + 0.5).astype(np.int64)


def thresholds(nby: int, nbx: int, dither_size: int) -> np.ndarray:
    """eq. (11): the matrix entry ``Mr[R]`` of every block, ``R = (cy mod 8) 8 + (cx mod 8)``,
    ``(cx, cy) = (bx // D, by // D)`` (nby x nbx int)."""
    cy = (np.arange(nby) // dither_size) % 8
    cx = (np.arange(nbx) // dither_size) % 8
    return BAYER_PAPER[cy[:, None], cx[None, :]]


def level_values(levels: int) -> np.ndarray:
    """``level_j = j / (L - 1)`` (sRGB 0..1), evenly spaced in sRGB codes."""
    return np.arange(levels, dtype=np.float64) / (levels - 1)


def count_k(f) -> np.ndarray:
    """``k = floor(64 f + 0.5)`` (0..64): the number of matrix entries that take the upper
    colour."""
    return np.floor(64.0 * np.asarray(f, dtype=np.float64) + 0.5).astype(np.int64)


def level_tables(levels: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per 8-bit code ``q`` (256,): the lower level index ``j`` (``level_j <= q/255 <=
    level_j+1``), the linear-light fraction ``f = (lin(C) - lin(lo)) / (lin(hi) - lin(lo))``
    (0 on a level) and ``k = floor(64 f + 0.5)``. ``bayer`` outputs level ``j + 1`` where
    ``Mr[R] <= k``, else level ``j``."""
    q = np.arange(256, dtype=np.int64)
    j = (q * (levels - 1)) // 255
    on_level = (q * (levels - 1)) % 255 == 0
    j = np.minimum(j, levels - 1)
    lv = level_values(levels)
    lo = lv[j]
    hi = lv[np.minimum(j + 1, levels - 1)]
    lin_c, lin_lo, lin_hi = srgb_decode(q / 255.0), srgb_decode(lo), srgb_decode(hi)
    span = np.where(on_level, 1.0, lin_hi - lin_lo)
    f = np.where(on_level, 0.0, (lin_c - lin_lo) / span)
    return j, f, count_k(f)


def _nearest_level_float(v: np.ndarray, levels: int) -> np.ndarray:
    """The level nearest to sRGB value ``v`` in linear light (upper on ``f > 0.5``)."""
    v = np.clip(v, 0.0, 1.0)
    j = np.clip(np.floor(v * (levels - 1)).astype(np.int64), 0, levels - 2)
    lv = level_values(levels)
    lo, hi = lv[j], lv[j + 1]
    f = (srgb_decode(v) - srgb_decode(lo)) / (srgb_decode(hi) - srgb_decode(lo))
    return np.where(f > 0.5, hi, lo)


def _palette_pick(c_lin: np.ndarray, pal_lin: np.ndarray):
    """For ``M x 3`` linear colours: ``p1`` (nearest palette index, eq. 9-weighted squared
    distance in linear RGB), ``p2`` (the other index whose segment ``[p1, p2]`` passes nearest)
    and ``f`` (the clamped projection on that segment), all in the weighted metric. Segments
    within ``SEGMENT_TIE`` of the nearest are equally near: the one with the nearest ``p2`` to
    ``p1`` wins (collinear colours, e.g. greys, put ``lin(C)`` on several segments). Remaining
    ties: the lowest index. A one-colour palette gives ``p2 = p1``, ``f = 0``."""
    n = len(pal_lin)
    M = len(c_lin)
    p1 = np.empty(M, dtype=np.int64)
    p2 = np.empty(M, dtype=np.int64)
    f = np.empty(M, dtype=np.float64)
    chunk = max(1, _CHUNK * 16 // n)
    for s in range(0, M, chunk):
        c = c_lin[s:s + chunk]
        d = c[:, None, :] - pal_lin[None, :, :]
        dist = np.sum(_W * d * d, axis=-1)
        i1 = np.argmin(dist, axis=1)
        a = pal_lin[i1]                                           # m x 3
        v = pal_lin[None, :, :] - a[:, None, :]                   # m x n x 3
        vv = np.sum(_W * v * v, axis=-1)
        t = np.sum(_W * (c - a)[:, None, :] * v, axis=-1) / np.where(vv > 0, vv, 1.0)
        t = np.where(vv > 0, np.clip(t, 0.0, 1.0), 0.0)
        r = (c - a)[:, None, :] - t[..., None] * v
        seg = np.sum(_W * r * r, axis=-1)
        if n > 1:
            seg[np.arange(len(c)), i1] = np.inf
        # collinear palette colours (greys) give several segments through lin(C): those within
        # SEGMENT_TIE of the nearest count as equally near, and the shortest of them wins
        near = seg <= np.min(seg, axis=1, keepdims=True) + SEGMENT_TIE
        i2 = np.argmin(np.where(near, vv, np.inf), axis=1)
        if n == 1:
            i2 = i1
        p1[s:s + chunk], p2[s:s + chunk] = i1, i2
        f[s:s + chunk] = np.where(i2 == i1, 0.0, t[np.arange(len(c)), i2])
    return p1, p2, f


def _resolve_palette(params: DitherParams, palette):
    if palette is not None:
        pal = np.asarray(palette, dtype=np.float64).reshape(-1, 3)
        if not 1 <= len(pal) <= 256:
            raise ValueError("a palette holds 1..256 colours")
        return pal
    if params.palette == "auto":
        raise ValueError("the 'auto' palette needs its colours (palette=)")
    if params.palette:
        return load_palette(params.palette)
    return None


def dither(block_C, params: DitherParams, palette=None, thresholds_map=None,
           highlight_mask=None, highlight: float = 0.0) -> np.ndarray:
    """Dither the block colours ``block_C`` (nby x nbx x 3 sRGB 0..1, indexed ``[by, bx]``).

    Returns nby x nbx x 3 sRGB values that are exactly level values ``j / (L - 1)`` or palette
    colours. ``palette`` (n x 3 sRGB) overrides ``params.palette`` (a name or file, loaded with
    :func:`pixelview.palettes.load_palette`); with neither, ``params.levels`` levels per channel.

    Modes (``docs/algorithm.md`` stage 9): ``bayer`` (levels: per channel, upper level where
    ``Mr[R] <= k``; palette: ``p2`` where ``Mr[R] <= k`` else ``p1``); ``none`` (nearest level in
    linear light, upper only on ``f > 0.5``; nearest palette colour); ``paper`` (eq. 9 luma ``Y``
    of the codes, rounded to a code, dithered to the levels = ``f``; ``d = max(f, C X)``;
    ``out = (1 - s) C + s d``; nearest level in linear light, or nearest palette colour).
    With a palette and ``palette_rule = 'pair'``, ``bayer`` uses
    :func:`pixelview.reference.palette_rule.pair_pick`.

    ``thresholds_map`` (nby x nbx ints 1..64) replaces eq. (11)'s entries (dither anchors,
    :mod:`pixelview.reference.stable`). ``highlight_mask`` (nby x nbx bool) with ``highlight >
    0``: those blocks take the colour moved towards white, ``1 - (1 - lin(C)) (1 - h)``, as an
    8-bit code, quantised like ``none`` mode (geometry outline highlights).
    """
    out = _dither(block_C, params, palette, thresholds_map)
    if highlight_mask is not None and highlight > 0.0:
        hm = np.asarray(highlight_mask, dtype=bool)
        if hm.any():
            c = quantize8(block_C) / 255.0
            hl = 1.0 - (1.0 - srgb_decode(c)) * (1.0 - highlight)
            hcode = quantize8(srgb_encode(hl)) / 255.0
            flat = _dither(hcode, params.replace(mode="none"), palette, None)
            out = np.where(hm[..., None], flat, out)
    return out


def _dither(block_C, params: DitherParams, palette, thresholds_map) -> np.ndarray:
    q = quantize8(block_C)
    nby, nbx = q.shape[:2]
    c = q / 255.0
    thr = (thresholds(nby, nbx, params.dither_size) if thresholds_map is None
           else np.asarray(thresholds_map, dtype=np.int64))
    pal = _resolve_palette(params, palette)
    L = params.levels

    if params.mode == "paper":
        # eq. (9): Rec. 601 luma of the codes, rounded half up to a code (integer arithmetic)
        qy = (299 * q[..., 0] + 587 * q[..., 1] + 114 * q[..., 2] + 500) // 1000
        j, _, k = level_tables(L)
        lv = level_values(L)
        fy = np.where(thr <= k[qy], lv[np.minimum(j[qy] + 1, L - 1)], lv[j[qy]])
        d = np.maximum(fy[..., None], c * params.X)
        out = (1.0 - params.strength) * c + params.strength * d
        if pal is None:
            return _nearest_level_float(out, L)
        p1, _, _ = _palette_pick(srgb_decode(np.clip(out, 0, 1)).reshape(-1, 3),
                                 srgb_decode(pal))
        return pal[p1].reshape(nby, nbx, 3)

    if pal is None:
        j, f, k = level_tables(L)
        lv = level_values(L)
        jq, fq, kq = j[q], f[q], k[q]
        up = lv[np.minimum(jq + 1, L - 1)]
        lo = lv[jq]
        if params.mode == "none":
            return np.where(fq > 0.5, up, lo)
        return np.where(thr[..., None] <= kq, up, lo)

    if params.mode == "bayer" and params.palette_rule == "pair":
        p1, p2, k = pair_pick(q.reshape(-1, 3), srgb_decode(c).reshape(-1, 3), pal,
                              srgb_decode(pal), params.hue_penalty)
        idx = np.where(thr <= k.reshape(nby, nbx), p2.reshape(nby, nbx), p1.reshape(nby, nbx))
        return pal[idx]
    p1, p2, f = _palette_pick(srgb_decode(c).reshape(-1, 3), srgb_decode(pal))
    if params.mode == "none":
        return pal[p1].reshape(nby, nbx, 3)
    k = count_k(f).reshape(nby, nbx)
    idx = np.where(thr <= k, p2.reshape(nby, nbx), p1.reshape(nby, nbx))
    return pal[idx]
