"""Issue 20's small items (docs/lines.md, docs/objects.md): an object's own ``outline_color``
colours its lines in the line stage; an 'auto' palette is fitted to the hue-shifted colours
(render and sprites)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.chain.request import RenderRequest
from pixelview.params import ChainParams
from pixelview.params_objects import ObjectParams
from pixelview.passes.objects import resolve
from pixelview.reference import fills, lines
from pixelview.reference import dither as rdither

from scenes import primitive_scene
from test_lines import ART_CASES, SIZE, _centres

MAGENTA = (1.0, 0.0, 0.5)          # in no built-in palette: only the object's lines have it


@pytest.fixture(scope="module")
def primitives(pipeline):
    pipeline.set_scene(primitive_scene())
    return pipeline


def _key_depth(f, P):
    ids = _centres(f, "ids", P, False)
    depth = _centres(f, "depth", P, False)
    return np.where(ids > 0, np.floor(ids + 0.5), -1).astype(np.int64), depth


@pytest.mark.parametrize("line_color", ["fixed", "selout"])
def test_an_objects_outline_color_colours_its_lines(primitives, line_color):
    """The line stage honours an object's ``outline_color``: its line blocks (its own, and the
    background ones beside it) take that colour over the class colour and sel-out; the GPU's
    blocks are the reference composite's with the same object table."""
    from pixelview.palettes import load_palette

    items = sorted(primitives.scene.scene.items, key=lambda it: it.object_id)
    target = items[0]
    p = (ChainParams().set("output", size=SIZE).apply(ART_CASES["classes"])
         .set("art", pixel_perfect=True, inner_lines=True, line_color=line_color)
         .set("dither", palette="pico8")
         .set_object(target.name, ObjectParams(outline_color=MAGENTA)))
    f = primitives.render(p, RenderRequest.everything())
    assert f.plan.line_draw and "outline" in f.plan.objects
    P = p.pixelate.pixel_size
    key, depth = _key_depth(f, P)
    table = dict(enumerate(resolve(primitives.scene.scene, p), start=1))
    want = lines.line_state(f.read("outline") > 0.5, key, p.art, depth, table)
    assert np.array_equal(f.read("lines")[..., 0] > 0.5, want["line"])
    got_d = f.read("dithered").astype(np.float64)[..., :3]
    D = np.concatenate([got_d, (key >= 0)[..., None].astype(np.float64)], -1)
    ref = fills.composite_blocks(D, want, key, p.art, p.pixelate.outline_color,
                                 load_palette("pico8"), p.dither.levels, table)
    got = f.read("final_blocks").astype(np.float64)
    bad = np.any(np.abs(got[..., :3] - ref[..., :3]) > 1.01 / 255, axis=-1)
    assert np.mean(bad) <= 0.002, f"{bad.sum()} of {bad.size} blocks"
    # exactly the target's lines are magenta, and there are some
    codes = np.rint(got[..., :3] * 255).astype(int)
    magenta = np.all(codes == np.rint(np.array(MAGENTA) * 255).astype(int), axis=-1)
    own = np.zeros_like(magenta)
    for y, x in zip(*np.nonzero(want["line"])):
        own[y, x] = lines.line_object(key, y, x) == target.object_id
    assert own.sum() >= 10
    assert np.array_equal(magenta, own)


def test_without_the_key_no_line_takes_the_colour(primitives):
    p = (ChainParams().set("output", size=SIZE).apply(ART_CASES["classes"])
         .set("art", pixel_perfect=True, line_color="selout").set("dither", palette="pico8"))
    f = primitives.render(p, RenderRequest.everything())
    codes = np.rint(f.read("final_blocks")[..., :3] * 255).astype(int)
    assert not np.any(np.all(codes == np.rint(np.array(MAGENTA) * 255).astype(int), axis=-1))


def test_an_auto_palette_holds_the_hue_shifted_colours(primitives):
    """The hue shift runs before an 'auto' palette's fit: with as many colours as the frame
    has, the palette is the shifted colours themselves, so the undithered ('none') blocks are
    the shifted block colours, code for code (fitted before the shift, they would be snapped
    to unshifted ones)."""
    p = (ChainParams().set("output", size=SIZE)
         .apply({"art": {"hue_shift": 1.0, "pixel_perfect": True},
                 "dither": {"mode": "none", "palette": "auto", "auto_colors": 256},
                 "lighting": {"toon_bands": 3}, "pixelate": {"geometry_outline": True},
                 "edge": {"source": "none"}}))
    f = primitives.render(p, RenderRequest.everything())
    names = [s.name for s in f.plan.steps]
    assert names.index("lines") < names.index("auto_palette") < names.index("dither")
    key, _ = _key_depth(f, p.pixelate.pixel_size)
    pix = f.read("pixelated").astype(np.float64)[..., :3]
    shifted = fills.hue_shift(pix, p.art)
    cov = key >= 0
    assert len(np.unique(rdither.quantize8(shifted[cov]), axis=0)) <= 256
    got = np.rint(f.read("dithered")[..., :3].astype(np.float64) * 255)[cov]
    want = np.floor(np.clip(shifted[cov], 0, 1) * 255 + 0.5)
    moved = np.any(np.abs(want - np.floor(pix[cov] * 255 + 0.5)) > 1, axis=-1)
    assert moved.mean() > 0.3                       # the shift changes most covered blocks
    same = np.all(np.abs(got - want) <= 1, axis=-1)     # a code: float ties of the shift
    assert same.mean() >= 0.99
    assert np.allclose(f.read("shifted")[..., :3][cov], shifted[cov], atol=2e-4)


def test_a_sprite_sheets_auto_palette_holds_the_hue_shifted_colours(primitives, tmp_path):
    """The sheet's 'auto' palette (its first pass) is fitted to the shifted colours too: with
    room for every colour it differs from the palette of the same sheet without the shift
    (fitted before the shift, the two were the same: the probe saw the pixelation's own)."""
    from pixelview.palettes import load_palette
    from pixelview.sprites import render as sprites

    p = (ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
         .set("sprites", directions=2, pitches="20", sprite_size=32)
         .apply({"art": {"hue_shift": 1.0},
                 "dither": {"mode": "none", "palette": "auto", "auto_colors": 256},
                 "lighting": {"toon_bands": 3}}))
    pals = []
    for k, q in enumerate((p, p.set("art", hue_shift=0.0))):
        sheet = sprites.render_sheet(primitives, q, "prims", hex_path=tmp_path / f"{k}.hex")
        pal = {tuple(c) for c in np.rint(load_palette(tmp_path / f"{k}.hex") * 255).astype(int)}
        img = sheet.layers["color"]
        oc = tuple(np.rint(np.array(q.pixelate.outline_color) * 255).astype(int))
        assert {tuple(c) for c in img[img[..., 3] == 255][:, :3]} <= pal | {oc}
        pals.append(pal)
    shifted, plain = pals
    assert len(shifted) > 8 and len(shifted & plain) < len(shifted) // 2
