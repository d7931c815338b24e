"""The colour layer (pixelview/color.py) against the independent float64 reference, and the
layering rules: each conversion written once in production code, which never imports the
reference."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from pixelview import color
from pixelview.reference import color as rcolor
from pixelview.reference import palette_rule as rpal
from pixelview.reference.pixelate import block_grid as rblock_grid

PKG = Path(__file__).resolve().parents[1] / "pixelview"


def test_srgb_and_oklab_match_the_reference():
    c = np.concatenate([np.arange(256) / 255.0, np.random.default_rng(0).random(1000)])
    assert np.array_equal(color.srgb_decode(c), rcolor.srgb_decode(c))
    assert np.array_equal(color.srgb_encode(c), rcolor.srgb_encode(c))
    rgb = np.random.default_rng(1).random((500, 3))
    np.testing.assert_allclose(color.oklab(rgb), rpal.oklab(rgb), rtol=0, atol=1e-15)
    # out of range: clamped (production only ever feeds colours)
    assert color.srgb_decode(-0.5) == 0.0 and color.srgb_decode(2.0) == 1.0


def test_codes_round_half_up_and_clamp():
    assert list(color.to_codes([0.0, 0.5 / 255, 1.5 / 255, 1.0, -1.0, 7.0])) == \
        [0, 1, 2, 255, 0, 255]
    k = np.arange(256)
    assert np.array_equal(color.to_codes((k / 255.0).astype(np.float32)), k)
    assert color.to_codes(np.float32(0.3)).dtype == np.uint8
    assert color.to_codes([0.2], np.int64).dtype == np.int64


@pytest.mark.parametrize("W,H,P", [(1, 1, 4), (17, 5, 4), (320, 200, 3), (5, 7, 64), (8, 8, 1)])
def test_block_grid_is_the_ceiling_division(W, H, P):
    g = rblock_grid(W, H, P)
    assert color.block_grid((W, H), P) == (g.nbx, g.nby)
    cx, cy = color.block_centres(W, H, P)
    assert np.array_equal(cx, g.cx) and np.array_equal(cy, g.cy)


def _production_sources():
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).as_posix()
        if rel.startswith("reference/"):
            continue
        yield rel, path.read_text(encoding="utf-8")


def test_production_code_never_imports_the_reference():
    # the benchmark measures against the reference: it is the one reader outside it
    bad = [rel for rel, src in _production_sources() if not rel.startswith("bench/")
           and re.search(r"^\s*from \.+reference|^\s*import pixelview\.reference|"
                         r"from pixelview\.reference", src, re.M)]
    assert bad == []


@pytest.mark.parametrize("what,pattern", [
    ("sRGB decode", r"0\.04045"), ("sRGB encode", r"0\.0031308"),
    ("OKLab", r"0\.4122214708"), ("8-bit code rounding", r"255(\.0)? \+ 0\.5"),
    ("block-grid ceiling division", r"-\(-.*//\s*(int\()?(P|block)\b")])
def test_each_conversion_is_written_once(what, pattern):
    where = [rel for rel, src in _production_sources() if re.search(pattern, src)]
    assert where == ["color.py"], f"{what} written in {where}"
