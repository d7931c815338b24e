"""Ordered dither of the reference (``pixelview.reference.dither``; spec stage 9, eq. 9-11)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.palettes import load_palette
from pixelview.params import DitherParams
from pixelview.reference.dither import BAYER_PAPER, dither, level_tables, thresholds


def lin(c):
    """sRGB decode written here independently of the reference."""
    c = np.asarray(c, dtype=float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def bayer(n):
    """The standard Bayer index matrix, by recursion."""
    m = np.array([[0, 2], [3, 1]])
    while m.shape[0] < n:
        m = np.block([[4 * m, 4 * m + 2], [4 * m + 3, 4 * m + 1]])
    return m


def test_matrix_is_eq10_as_printed():
    assert list(BAYER_PAPER[0]) == [1, 49, 13, 61, 4, 52, 16, 64]
    assert list(BAYER_PAPER[7]) == [43, 27, 39, 23, 42, 26, 38, 22]
    assert sorted(BAYER_PAPER.ravel()) == list(range(1, 65))
    # the printed matrix is the transpose of the usual Bayer index matrix, plus one
    assert np.array_equal(BAYER_PAPER - 1, bayer(8).T)


def test_eq11_index_with_dither_size():
    for D in (1, 2, 3):
        t = thresholds(19, 27, D)
        for by in (0, 5, 18):
            for bx in (0, 7, 26):
                cy, cx = by // D, bx // D
                R = (cy % 8) * 8 + (cx % 8)
                assert t[by, bx] == BAYER_PAPER.ravel()[R]


@pytest.mark.parametrize("D", [1, 2, 3])
def test_constant_grey_lights_the_k_smallest_entries_of_every_tile(D):
    nby, nbx = 8 * D * 2 + 3, 8 * D * 2 + 5          # partial tiles too
    ks = []
    for code in (0, 1, 20, 64, 100, 128, 188, 200, 254, 255):
        block = np.full((nby, nbx, 3), code / 255.0)
        out = dither(block, DitherParams(levels=2, dither_size=D))
        assert set(np.unique(out)) <= {0.0, 1.0}
        k = int(np.floor(64 * lin(code / 255.0) + 0.5))
        ks.append(k)
        on = out[..., 0] == 1.0
        assert np.array_equal(on, out[..., 1] == 1.0) and np.array_equal(on, out[..., 2] == 1.0)
        # D x D blocks share a cell; each cell takes the matrix entry of its position
        cells = on[::D, ::D]
        for ty in range(0, cells.shape[0] - 7, 8):
            for tx in range(0, cells.shape[1] - 7, 8):
                tile = cells[ty:ty + 8, tx:tx + 8]
                assert tile.sum() == k
                assert np.array_equal(tile, BAYER_PAPER <= k)
        assert np.array_equal(on, np.kron(cells, np.ones((D, D), bool))[:nby, :nbx])
    assert ks == sorted(ks) and ks[0] == 0 and ks[-1] == 64


@pytest.mark.parametrize("L", [2, 3, 4, 6, 16, 256])
def test_levels_outputs_are_exact_levels_and_level_codes_pass_through(L):
    rng = np.random.default_rng(L)
    block = rng.integers(0, 256, (16, 24, 3)) / 255.0
    out = dither(block, DitherParams(levels=L))
    j = np.rint(out * (L - 1))
    assert np.array_equal(out, j / (L - 1))
    # the two levels around the input
    c = np.floor(block * 255 + 0.5) / 255
    assert np.all(out >= np.floor(c * (L - 1) + 1e-9) / (L - 1) - 1e-12)
    assert np.all(out <= np.ceil(c * (L - 1) - 1e-9) / (L - 1) + 1e-12)
    codes = [q for q in range(256) if (q * (L - 1)) % 255 == 0]
    for q in codes:
        o = dither(np.full((8, 8, 3), q / 255.0), DitherParams(levels=L))
        assert np.all(o == (q * (L - 1) // 255) / (L - 1))


def test_a_dithered_tile_emits_the_light_of_its_colour():
    L = 4
    lv = np.arange(L) / (L - 1)
    for code in range(0, 256, 7):
        out = dither(np.full((8, 8, 3), code / 255.0), DitherParams(levels=L))
        c = code / 255.0
        j = min(int(np.floor(c * (L - 1) + 1e-12)), L - 2)
        span = lin(lv[j + 1]) - lin(lv[j])
        assert abs(lin(out[..., 0]).mean() - lin(c)) <= span / 128 + 1e-12


def test_level_tables():
    for L in (2, 4, 7, 256):
        j, f, k = level_tables(L)
        assert np.all((0 <= k) & (k <= 64)) and np.all((0 <= f) & (f <= 1))
        on = (np.arange(256) * (L - 1)) % 255 == 0
        assert np.all(k[on] == 0)
        # within one interval k grows with the code
        for jj in np.unique(j):
            kk = k[j == jj]
            assert np.all(np.diff(kk) >= 0)


def test_none_mode_is_the_nearest_level_in_linear_light():
    L = 5
    lv = np.arange(L) / (L - 1)
    codes = np.arange(256)
    out = dither(np.repeat(codes[None, :, None] / 255.0, 3, axis=2), DitherParams(mode="none",
                                                                                levels=L))
    d = np.abs(lin(lv)[None, :] - lin(codes / 255.0)[:, None])
    want = lv[np.argmin(d, axis=1)]
    assert np.array_equal(out[0, :, 0], want)


PALETTES = ["pico8", "gameboy", "nes", "cga", "grey4", "cga4_1_high"]


@pytest.mark.parametrize("name", PALETTES)
@pytest.mark.parametrize("mode", ["bayer", "none"])
def test_palette_colours_pass_through_unchanged(name, mode):
    pal = load_palette(name)
    block = np.repeat(pal[None, :, :], 8, axis=0)              # 8 x n x 3
    out = dither(block, DitherParams(mode=mode), palette=pal)
    assert np.array_equal(out, block)


@pytest.mark.parametrize("name", PALETTES)
def test_palette_outputs_are_palette_colours(name):
    pal = load_palette(name)
    rng = np.random.default_rng(0)
    block = rng.random((12, 20, 3))
    for mode in ("bayer", "none", "paper"):
        out = dither(block, DitherParams(mode=mode), palette=pal)
        hit = np.all(out[:, :, None, :] == pal[None, None, :, :], axis=-1).any(axis=-1)
        assert hit.all(), mode


def test_palette_bayer_between_two_greys_lights_k_entries():
    """grey4 is collinear: lin(C) lies on several segments; the dither must mix the two
    neighbouring greys, p1 the nearer one, p2 on the k smallest entries (the 'segment' rule;
    the default 'pair' rule: tests/test_palette_rule.py)."""
    pal = load_palette("grey4")                                # 00 55 AA FF
    lo, hi = 0x55 / 255, 0xAA / 255
    for code in (90, 100, 120, 140, 160):
        c = code / 255.0
        out = dither(np.full((8, 8, 3), c), DitherParams(palette_rule="segment"),
                     palette=pal)[..., 0]
        assert set(np.unique(out)) <= {lo, hi}
        pair = dither(np.full((8, 8, 3), c), DitherParams(), palette=pal)[..., 0]
        assert set(np.unique(pair)) <= {lo, hi}          # the same two greys, the same mix:
        assert abs(np.sum(pair == hi) - np.sum(out == hi)) <= 1
        f = (lin(c) - lin(lo)) / (lin(hi) - lin(lo))
        p1, p2, frac = (lo, hi, f) if f <= 0.5 else (hi, lo, 1.0 - f)
        k = int(np.floor(64 * frac + 0.5))
        assert np.array_equal(out == p2, BAYER_PAPER <= k), code


def test_params_palette_name_is_loaded():
    block = np.random.default_rng(1).random((8, 8, 3))
    a = dither(block, DitherParams(palette="pico8"))
    b = dither(block, DitherParams(), palette=load_palette("pico8"))
    assert np.array_equal(a, b)


def test_paper_mode():
    rng = np.random.default_rng(5)
    block = rng.random((16, 16, 3))
    L = 4
    out = dither(block, DitherParams(mode="paper", levels=L))
    assert np.array_equal(out, np.rint(out * (L - 1)) / (L - 1))
    # strength 0: the nearest level of the colour itself (as mode 'none')
    a = dither(block, DitherParams(mode="paper", levels=L, strength=0.0))
    b = dither(block, DitherParams(mode="none", levels=L))
    assert np.array_equal(a, b)
    # X = 0, strength 1: the dithered luma alone, a grey
    g = dither(block, DitherParams(mode="paper", levels=L, X=0.0))
    assert np.array_equal(g[..., 0], g[..., 1]) and np.array_equal(g[..., 0], g[..., 2])
    # a grey input keeps its dithered grey (Y of a grey code is the code)
    grey = np.full((8, 8, 3), 100 / 255.0)
    gg = dither(grey, DitherParams(mode="paper", levels=2, X=0.0))
    bb = dither(grey, DitherParams(mode="bayer", levels=2))
    assert np.array_equal(gg, bb)


def test_input_is_quantised_to_8bit_codes_first():
    c = 100 / 255.0
    a = dither(np.full((8, 8, 3), c), DitherParams())
    b = dither(np.full((8, 8, 3), c + 0.4 / 255), DitherParams())
    assert np.array_equal(a, b)
