"""The reference post chain (spec stages 2-10) end to end, on synthetic and real images."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pixelview.palettes import load_palette
from pixelview.params import ChainParams
from pixelview.reference.chain import post_chain
from pixelview.reference.synthetic import disk_coverage

STAGES = ("gray", "blur", "gx", "gy", "magnitude", "nms", "edges", "subpixel", "pixelated",
          "dithered", "outline", "final")
from loader_util import MODELS  # noqa: E402

FUZE = MODELS / "fuze" / "fuze uv.jpg"


def disk_scene(W=40, H=32):
    cov = disk_coverage(W, H, W / 2 - 0.3, H / 2 + 0.2, 10.0, n=4)
    C = np.empty((H, W, 3))
    C[:] = (0.16, 0.17, 0.22)
    C = C * (1 - cov[..., None]) + np.array([0.9, 0.5, 0.2]) * cov[..., None]
    return C, cov > 0.5


def test_stage_shapes_and_final_colours():
    C, cov = disk_scene()
    p = ChainParams().set("pixelate", pixel_size=4)
    r = post_chain(C, p, coverage=cov)
    assert set(STAGES) <= set(r)
    H, W = C.shape[:2]
    for k in ("gray", "blur", "gx", "gy", "magnitude", "nms", "edges"):
        assert r[k].shape == (H, W), k
    assert r["subpixel"].shape == (H, W, 2)
    assert r["pixelated"].shape == (8, 10, 3) and r["dithered"].shape == (8, 10, 3)
    assert r["final"].shape == (H, W, 4) and np.all(r["final"][..., 3] == 1)
    assert r["edges"].any() and r["outline"].any()
    oc = np.array(p.pixelate.outline_color)
    for by in range(8):
        for bx in range(10):
            blk = r["final"][by * 4:(by + 1) * 4, bx * 4:(bx + 1) * 4, :3]
            want = oc if r["outline"][by, bx] else r["dithered"][by, bx]
            assert np.all(blk == want)
    # dithered values are levels where the block centre is covered; background blocks keep
    # their colour's 8-bit code (no pattern over empty space)
    L = p.dither.levels
    d = r["dithered"]
    fg = cov[np.minimum(np.arange(8) * 4 + 2, H - 1)][:, np.minimum(np.arange(10) * 4 + 2, W - 1)]
    assert fg.any() and (~fg).any()
    assert np.array_equal(d[fg], np.rint(d[fg] * (L - 1)) / (L - 1))
    codes = np.floor(r["pixelated"] * 255 + 0.5) / 255
    assert np.array_equal(d[~fg], codes[~fg])


def test_outline_blocks_follow_the_disk_rim():
    C, cov = disk_scene(64, 64)
    r = post_chain(C, ChainParams().set("pixelate", pixel_size=4))
    by, bx = np.nonzero(r["outline"])
    rad = np.hypot(bx * 4 + 1.5 - (32 - 0.3), by * 4 + 1.5 - (32 + 0.2))
    assert np.all(np.abs(rad - 10.0) <= 4.0)


def test_source_none_has_no_outlines_and_transparent_alpha():
    C, cov = disk_scene()
    p = ChainParams().set("edge", source="none").set("output", transparent=True)
    r = post_chain(C, p, coverage=cov)
    assert not r["edges"].any() and not r["outline"].any()
    a = r["final"][..., 3]
    assert set(np.unique(a)) == {0.0, 1.0}
    assert a[16, 20] == 1.0 and a[0, 0] == 0.0


def test_geometry_and_both_sources():
    H, W = 24, 32
    z = np.zeros((H, W))
    z[6:18, 8:24] = 2.0                                  # a box in front of the background
    n = np.zeros((H, W, 3))
    n[..., 2] = 1.0
    ids = (z > 0).astype(int)
    C = np.where((z > 0)[..., None], 0.8, 0.2) * np.ones(3)
    g = dict(depth=z, normal=n, ids=ids)
    rg = post_chain(C, ChainParams().set("edge", source="geometry"), geometry=g)
    ys, xs = np.nonzero(rg["edges"])
    assert len(xs) and np.all(z[ys, xs] > 0)             # on the nearer (covered) side
    assert np.all(rg["subpixel"] == 0)
    rb = post_chain(C, ChainParams().set("edge", source="both"), geometry=g)
    ri = post_chain(C, ChainParams())
    assert np.array_equal(rb["edges"], ri["edges"] | rg["edges"])
    assert np.all(rb["outline"] >= (ri["outline"] | rg["outline"]))
    with pytest.raises(ValueError):
        post_chain(C, ChainParams().set("edge", source="geometry"))


def test_block_resolution_fast_path():
    C, cov = disk_scene(48, 48)
    p = ChainParams().set("edge", resolution="block").set("pixelate", pixel_size=4,
                                                          mode="center")
    r = post_chain(C, p)
    assert r["edges"].shape == (12, 12) and r["gray"].shape == (12, 12)
    assert np.array_equal(r["outline"], r["edges"])
    assert r["outline"].any()
    pl = ChainParams().set("lighting", resolution="block").set("pixelate", mode="average")
    r2 = post_chain(C, pl)
    g = r2["pixelated"]
    assert np.array_equal(g, C[2::4, 2::4])              # centre samples


@pytest.mark.parametrize("shape,P", [((1, 1), 4), ((1, 17), 4), ((17, 1), 4), ((5, 7), 64)])
def test_tiny_images_finite(shape, P):
    rng = np.random.default_rng(0)
    C = rng.random(shape + (3,))
    for mode in ("center", "average", "edge_aware"):
        for dm in ("bayer", "paper", "none"):
            p = ChainParams().set("pixelate", pixel_size=P, mode=mode).set("dither", mode=dm)
            r = post_chain(C, p)
            for k in STAGES:
                assert np.all(np.isfinite(np.asarray(r[k], dtype=float))), (k, mode, dm)
            assert r["final"].shape == shape + (4,)


def test_palette_chain_uses_only_palette_and_outline_colours():
    C, _ = disk_scene()
    p = ChainParams().set("dither", palette="pico8")
    r = post_chain(C, p)
    cols = np.concatenate([load_palette("pico8"), [p.pixelate.outline_color]])
    px = r["final"][..., :3].reshape(-1, 3)
    assert np.all(np.any(np.all(px[:, None] == cols[None], axis=-1), axis=1))


@pytest.mark.skipif(not FUZE.exists(), reason="shared test data not present")
def test_real_image_chain():
    rgb = np.asarray(Image.open(FUZE).convert("RGB"))[200:456, 200:456] / 255.0
    r = post_chain(rgb, ChainParams())
    frac = r["edges"].mean()
    assert 0.01 < frac < 0.3                              # edges, not noise or nothing
    assert r["outline"].mean() < 0.8
    assert np.all(np.isfinite(r["final"]))
