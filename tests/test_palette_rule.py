"""Palettes beyond the paper (docs/algorithm.md, stage 9 rule 'pair', "Automatic palette"):
palette files, colours that pass through every dither unchanged, the pair rule's choices, the
GPU against the reference bit for bit, the automatic palette."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pixelview.auto_palette import auto_palette, covered_blocks, covered_colors, write_hex
from pixelview.palettes import BUILTIN, load_palette, palette_codes
from pixelview.params import ChainParams, DitherParams
from pixelview.reference import dither as rdither
from pixelview.reference.color import srgb_decode
from pixelview.reference.palette_rule import oklab

from scenes import primitive_scene

DATA = Path(__file__).parent / "data"
SWEETIE = ["1a1c2c", "5d275d", "b13e53", "ef7d57", "ffcd75", "a7f070", "38b764", "257179",
           "29366f", "3b5dc9", "41a6f6", "73eff7", "f4f4f4", "94b0c2", "566c86", "333c57"]


def hexes(pal):
    return [f"{r:02x}{g:02x}{b:02x}" for r, g, b in palette_codes(pal)]


def test_lospec_hex_and_gimp_gpl_samples_import_the_same_colours():
    h = load_palette(DATA / "sweetie-16.hex")
    g = load_palette(str(DATA / "sweetie-16.gpl"))
    assert hexes(h) == SWEETIE and hexes(g) == SWEETIE
    assert np.array_equal(h, g)


def test_write_hex_round_trips(tmp_path):
    pal = load_palette("pico8")
    write_hex(tmp_path / "p.hex", pal)
    assert np.array_equal(load_palette(tmp_path / "p.hex"), pal)


def palette_image(pal, reps=3):
    """Every palette colour on a block of its own, repeated over the 8x8 matrix positions."""
    n = len(pal)
    img = np.repeat(np.asarray(pal, np.float64)[None, :, :], 8 * reps, axis=0)
    return np.repeat(img, 8, axis=1)                      # (8 reps) x (8 n) blocks


@pytest.mark.parametrize("name", sorted(BUILTIN))
@pytest.mark.parametrize("rule", ["pair", "segment"])
@pytest.mark.parametrize("mode", ["bayer", "none"])
def test_palette_colours_pass_through_the_reference_unchanged(name, rule, mode):
    pal = load_palette(name)
    img = palette_image(pal, 1)
    out = rdither.dither(img, DitherParams(mode=mode, palette=name, palette_rule=rule))
    assert np.array_equal(out, img)


def test_palette_colours_pass_through_the_gpu_unchanged(pipeline):
    """Bayer and surface-free anchors alike: a block whose code is a palette colour stays."""
    for name in ("pico8", "nes", "gameboy", "cga", "grey4"):
        pal = load_palette(name)
        img = (palette_image(pal, 2) * 255 + 0.5).astype(np.uint8)
        for rule in ("pair", "segment"):
            p = ChainParams().set("dither", palette=name, palette_rule=rule) \
                .set("pixelate", pixel_size=1, outline=False).set("edge", source="none")
            f = pipeline.stylize(img, p)
            got = np.rint(f.read("dithered") * 255).astype(np.uint8)
            assert np.array_equal(got, img), (name, rule)


def test_pair_rule_dithers_pico8_greys_with_greys():
    """The known weakness of the segment rule: a mid grey on PICO-8 dithers lavender with dark
    green; the pair rule uses the two greys."""
    pal = load_palette("pico8")
    grey = np.full((8, 8, 3), 128 / 255)
    seg = rdither.dither(grey, DitherParams(palette="pico8", palette_rule="segment"))
    pair = rdither.dither(grey, DitherParams(palette="pico8", palette_rule="pair"))
    assert set(hexes(seg.reshape(-1, 3))) == {"83769c", "00e436"}      # lavender + green
    assert set(hexes(pair.reshape(-1, 3))) == {"5f574f", "c2c3c7"}
    # the cell's average light is still that of mid grey (eq. 9-weighted, within 0.005; the
    # PICO-8 greys are slightly warm)
    mean = srgb_decode(pair).reshape(-1, 3).mean(axis=0) @ np.array([0.299, 0.587, 0.114])
    assert abs(mean - srgb_decode(128 / 255)) < 0.005
    # and every grey of a ramp dithers between greys only (no hue in a grey ramp)
    ramp = np.repeat(np.linspace(0, 1, 64)[None, :, None], 8, axis=0).repeat(3, axis=2)
    out = rdither.dither(ramp, DitherParams(palette="pico8"))
    lab = oklab(srgb_decode(out.reshape(-1, 3)))
    used = {h for h in hexes(out.reshape(-1, 3))}
    assert used <= {"000000", "5f574f", "c2c3c7", "fff1e8", "1d2b53", "83769c"}, used
    assert np.hypot(lab[:, 1], lab[:, 2]).mean() < 0.02


def test_pair_rule_hue_penalty_zero_gives_the_best_area_average():
    """With hue_penalty 0 the lightness term alone trades accuracy for texture; the average
    error of the cell mix then is no worse than with the default penalty."""
    rng = np.random.default_rng(5)
    cols = rng.integers(0, 256, (400, 3)) / 255.0
    cells = np.repeat(np.repeat(cols[None], 8, axis=0), 8, axis=1)    # 8 x 3200: one per cell
    errs = {}
    for hp in (0.0, 1.0, 4.0):
        out = rdither.dither(cells, DitherParams(palette="pico8", hue_penalty=hp))
        mix = srgb_decode(out).reshape(8, 400, 8, 3).mean(axis=(0, 2))
        errs[hp] = np.linalg.norm(oklab(mix) - oklab(srgb_decode(cols)), axis=1).mean()
    assert errs[0.0] <= errs[1.0] <= errs[4.0]


@pytest.fixture(scope="module")
def prims(pipeline):
    pipeline.set_scene(primitive_scene())
    return pipeline


@pytest.mark.parametrize("palette", ["pico8", "nes", "gameboy"])
@pytest.mark.parametrize("hue_penalty", [1.0, 0.0])
def test_pair_rule_gpu_is_bit_exact_on_renders(prims, palette, hue_penalty):
    p = ChainParams().set("output", size=(240, 160)).set(
        "dither", palette=palette, hue_penalty=hue_penalty)
    f = prims.render(p)
    gpix = f.read("pixelated").astype(np.float64)
    cov = f.read("color")[..., 3] > 0.5
    ref = rdither.dither(gpix, p.dither)
    fg = cov[2::4, 2::4][:gpix.shape[0], :gpix.shape[1]]
    want = np.where(fg[..., None], np.floor(ref * 255 + 0.5),
                    np.floor(np.clip(gpix, 0, 1) * 255 + 0.5))
    got = np.rint(f.read("dithered").astype(np.float64) * 255)
    assert np.count_nonzero(got != want) == 0


def test_pair_rule_gpu_is_bit_exact_on_every_grey_and_random_colours(pipeline):
    rng = np.random.default_rng(11)
    img = np.concatenate([np.repeat(np.arange(256, dtype=np.uint8)[None, :, None], 8, 0)
                          .repeat(3, 2), rng.integers(0, 256, (24, 256, 3), dtype=np.uint8)])
    for pal in ("pico8", "cga", "grey4", str(DATA / "sweetie-16.hex")):
        p = ChainParams().set("dither", palette=pal).set("pixelate", pixel_size=1,
                                                          outline=False).set("edge", source="none")
        f = pipeline.stylize(img, p)
        got = np.rint(f.read("dithered") * 255)
        want = np.floor(rdither.dither(img / 255.0, p.dither) * 255 + 0.5)
        assert np.count_nonzero(got != want) == 0, pal


def test_auto_palette_keeps_a_frame_that_fits_and_fits_n_colours():
    rng = np.random.default_rng(2)
    few = rng.integers(0, 256, (6, 3)) / 255.0
    img = few[rng.integers(0, 6, 500)]
    pal = auto_palette(img, 8)
    assert {tuple(c) for c in palette_codes(pal)} == {tuple(c) for c in palette_codes(few)}
    # then nothing is dithered: every block is a palette colour
    out = rdither.dither(img.reshape(20, 25, 3), DitherParams(palette="pico8"), palette=pal)
    assert np.array_equal(out, img.reshape(20, 25, 3))
    many = rng.uniform(0, 1, (3000, 3))
    p16 = auto_palette(many, 16)
    assert len(p16) == 16 and np.array_equal(p16, auto_palette(many, 16))   # deterministic
    # the fitted colours are nearer the data than 16 random ones (k-means did its work)
    lab, lp, lr = (oklab(srgb_decode(a)) for a in (many, p16, rng.uniform(0, 1, (16, 3))))
    d = lambda c: np.min(np.linalg.norm(lab[:, None] - c[None], axis=2), axis=1).mean()
    assert d(lp) < 0.8 * d(lr)


def test_auto_palette_in_the_chain(prims):
    p = ChainParams().set("output", size=(160, 100)).set("dither", palette="auto",
                                                         auto_colors=8)
    f = prims.render(p)
    assert f.palette is not None and 2 <= len(f.palette) <= 8
    codes = {tuple(c) for c in np.rint(f.read("dithered").reshape(-1, 3) * 255).astype(int)}
    pal = {tuple(c) for c in palette_codes(f.palette)}
    bg = tuple(palette_codes(np.array([p.output.background]))[0])
    assert codes <= pal | {bg}


def test_the_colours_an_auto_palette_is_fitted_to_follow_the_callers_coverage_rule(prims):
    """One readback (``covered_colors``), the coverage rule a parameter: a frame's blocks by
    their own alpha > 0, a sprite sheet's by final_blocks' alpha > 0.5, cut to the blocks."""
    rng = np.random.default_rng(5)
    blocks = np.concatenate([rng.uniform(0, 1, (4, 6, 3)), rng.choice([0.0, 0.25, 1.0],
                                                                      (4, 6, 1))], axis=2)
    own = covered_colors(blocks)
    assert np.array_equal(own, blocks[..., :3][blocks[..., 3] > 0]) and own.dtype == np.float64
    cover = np.zeros((5, 7, 4))                  # a larger stage: cut to the blocks' 4 x 6
    cover[..., 3] = rng.choice([0.0, 0.5, 0.75], (5, 7))
    shown = covered_colors(blocks, cover, 0.5)
    assert np.array_equal(shown, blocks[..., :3][cover[:4, :6, 3] > 0.5])
    # the GPU's texture read back: in the units of the frame's own read of it (0..1), the
    # covered blocks only (the background's colour is not among them)
    f = prims.render(ChainParams().set("output", size=(96, 64)))
    with f.gpu.activate():
        got = covered_blocks(f.stage_texture("pixelated"))
    rgb = f.read("pixelated").reshape(-1, 3).astype(np.float64)
    assert 0 < len(got) < len(rgb)
    assert np.abs(got[:, None, :] - rgb[None, :, :]).max(-1).min(1).max() <= 1 / 510
