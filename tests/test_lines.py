"""Issue 20's stages (docs/lines.md): the line topology on synthetic shapes with known answers
(reference/lines.py), and every new GPU stage against its float64 twin, on both render paths
(full-resolution and block lighting) and both GL paths (4.5 and 3.3)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.bench import art_metrics as M
from pixelview.params import ChainParams
from pixelview.params_art import ArtParams
from pixelview.reference import dither as rdither
from pixelview.reference import fills, lines
from pixelview.chain.request import RenderRequest

from scenes import primitive_scene

PERFECT = ArtParams(pixel_perfect=True)


def thinned(mask, key=None):
    mask = np.asarray(mask, bool)
    key = np.zeros(mask.shape, np.int64) if key is None else key
    return lines.thin(mask, key)[0]


def assert_topology_kept(before, after):
    assert M.lines_8_components(after) == M.lines_8_components(before)
    assert M.background_4_components(after) == M.background_4_components(before)
    assert not np.any(after & ~before)          # only removals


def grid(rows):
    return np.array([[c == "#" for c in r] for r in rows])


def test_a_staircase_loses_every_l_corner_and_stays_one_line():
    m = np.zeros((12, 12), bool)
    for i in range(10):                           # a 4-connected 45-degree staircase
        m[i + 1, i + 1] = m[i + 1, i + 2] = True
    assert M.l_corners(m).sum() > 10
    t = thinned(m)
    assert M.l_corners(t).sum() == 0
    assert_topology_kept(m, t)
    assert M.one_pixel(t).sum() == t.sum()


def test_a_rectangle_outline_keeps_inside_and_outside_apart():
    m = grid(["..........",
              ".########.",
              ".#......#.",
              ".#......#.",
              ".########.",
              ".........."])
    t = thinned(m)
    assert_topology_kept(m, t)                  # two background regions, one line
    assert M.background_4_components(t) == 2
    assert M.l_corners(t).sum() == 0
    assert t.sum() == m.sum() - 4               # exactly the four corners went


def test_a_corner_between_two_regions_is_kept():
    m = grid(["....",
              ".##.",
              ".#..",
              "...."])
    key = np.zeros(m.shape, np.int64)
    key[:2, :] = 5                              # above the corner: another object
    key[1, 1] = 0
    assert not thinned(m, key)[1, 1]            # same region on both open sides: removed
    key2 = key.copy()
    key2[1, 0] = 7                              # the two open sides in different regions
    assert thinned(m, key2)[1, 1]


def test_a_block_cut_off_through_its_outer_diagonal_is_kept():
    m = grid([".....",
              ".#...",
              "..##.",
              "..#..",
              "....."])
    t = thinned(m)
    assert t[2, 2]                              # (1, 1) hangs on it diagonally
    assert_topology_kept(m, t)


@pytest.mark.parametrize("seed", range(6))
def test_random_lines_keep_their_topology(seed):
    """Random 4-connected walks and blob boundaries: every line's 8-connectivity and every
    other region's 4-connectivity before and after, no new line block."""
    rng = np.random.default_rng(seed)
    m = np.zeros((40, 40), bool)
    for _ in range(5):
        y, x = rng.integers(2, 38, 2)
        for _ in range(60):
            m[y, x] = True
            d = [(0, 1), (0, -1), (1, 0), (-1, 0)][rng.integers(4)]
            y, x = np.clip(y + d[0], 1, 38), np.clip(x + d[1], 1, 38)
    yy, xx = np.mgrid[0:40, 0:40]
    blob = (yy - 20) ** 2 / 150 + (xx - 18) ** 2 / 90 < 1
    m |= blob & ~(np.roll(blob, 1, 0) & np.roll(blob, -1, 0) & np.roll(blob, 1, 1)
                  & np.roll(blob, -1, 1))
    t = thinned(m)
    assert_topology_kept(m, t)
    assert M.l_corners(t).sum() < M.l_corners(m).sum()


def test_classes_and_their_switches():
    key = np.full((6, 8), -1, np.int64)
    key[1:5, 1:7] = 1
    key[2:4, 4:6] = 2                          # a second object inside the first
    depth = np.where(key == 2, 1.0, 2.0)       # ... nearer than the first
    outline = np.zeros(key.shape, bool)
    outline[1, 1:7] = True                     # on the silhouette
    outline[3, 2] = True                       # a crease inside object 1
    outline[2, 4] = True                       # object 2 against the farther object 1
    outer = lines.classify(outline, key, depth)
    assert outer[1, 1:7].all() and not outer[3, 2] and outer[2, 4]
    st = lines.line_state(outline, key, ArtParams(inner_lines=False), depth)
    assert not st["line"][3, 2] and st["line"][1, 3]
    st = lines.line_state(outline, key, ArtParams(outer_lines=False), depth)
    assert st["line"].sum() == 1 and st["line"][3, 2]


def test_flat_fill_cleans_an_orphan_but_not_across_a_line_or_an_object():
    C = np.full((5, 5, 3), 0.2)
    C[2, 2] = (0.9, 0.1, 0.1)                  # an orphan
    C[0, 0] = (0.9, 0.1, 0.1)                  # an orphan on a line
    line = np.zeros((5, 5), bool)
    line[0, 0] = True
    key = np.zeros((5, 5), np.int64)
    key[4, 4] = 3                              # an orphan alone in its object
    C[4, 4] = (0.1, 0.9, 0.1)
    out = fills.flat_fill(C, rdither.quantize8(C) / 255.0, line, key, 1)
    assert np.allclose(out[2, 2], 0.2) and np.allclose(out[0, 0], C[0, 0])
    assert np.allclose(out[4, 4], C[4, 4])
    assert M.orphans(np.dstack([np.rint(out * 255), np.full((5, 5), 255)]).astype(np.uint8)
                     )[1:4, 1:4].sum() == 0


def test_hue_shift_keeps_lightness_and_moves_toward_the_hues():
    art = ArtParams(hue_shift=1.0)
    grey = np.array([[[0.15, 0.15, 0.15], [0.95, 0.95, 0.95]]])
    out = fills.hue_shift(grey, art)
    lab0, lab1 = fills.oklab(fills.srgb_decode(grey)), fills.oklab(fills.srgb_decode(out))
    np.testing.assert_allclose(lab1[..., 0], lab0[..., 0], atol=0.02)
    for i, hue in ((0, art.shadow_hue), (1, art.highlight_hue)):
        h = np.degrees(np.arctan2(lab1[0, i, 2], lab1[0, i, 1])) % 360
        assert abs((h - hue + 180) % 360 - 180) < 25
    assert np.allclose(fills.hue_shift(grey, ArtParams()), grey, atol=1e-9)


def test_oklab_inverse_round_trips():
    rng = np.random.default_rng(0)
    lin = rng.uniform(0, 1, (100, 3))
    np.testing.assert_allclose(fills.oklab_inverse(fills.oklab(lin)), lin, atol=1e-7)


# -- GPU against the reference ------------------------------------------------------------
SIZE = (256, 160)
ART_CASES = {
    "perfect": {"art": {"pixel_perfect": True}},
    "selout_perfect_p3": {"art": {"pixel_perfect": True, "line_color": "selout"},
                          "pixelate": {"pixel_size": 3}},
    "classes": {"art": {"inner_lines": False, "outer_color": (0.9, 0.2, 0.1)},
                "pixelate": {"geometry_outline": True}, "edge": {"source": "geometry"}},
    "selout_palette": {"art": {"line_color": "selout", "pixel_perfect": True},
                       "dither": {"palette": "pico8"}},
    "flat_hue": {"art": {"flat_fill": 1, "hue_shift": 0.7}, "dither": {"mode": "none"}},
    "block_lighting": {"art": {"pixel_perfect": True, "line_color": "selout",
                               "flat_fill": 2}, "lighting": {"resolution": "block"},
                       "pixelate": {"geometry_outline": True}, "edge": {"source": "none"}},
}


def _centres(frame, name, P, block_gbuffer):
    a = frame.read(name)
    if block_gbuffer:
        return a
    H, W = a.shape[:2]
    cy = np.minimum(np.arange(-(-H // P)) * P + P // 2, H - 1)
    cx = np.minimum(np.arange(-(-W // P)) * P + P // 2, W - 1)
    return a[cy[:, None], cx[None, :]]


def art_parity(frame, p: ChainParams):
    """The line state exactly, the composite's blocks and the dithered fill within float
    ties, each from the GPU's own inputs."""
    P = p.pixelate.pixel_size
    block = frame.plan.pre_pixelated
    ids = _centres(frame, "ids", P, block and P > 1)
    depth = _centres(frame, "depth", P, block and P > 1)
    key = np.where(ids > 0, np.floor(ids + 0.5), -1).astype(np.int64)
    outline = frame.read("outline") > 0.5 if "outline" in frame.stages else \
        np.zeros(key.shape, bool)
    want = lines.line_state(outline, key, p.art, depth)
    st = frame.read("lines")
    assert np.array_equal(st[..., 0] > 0.5, want["line"])
    assert np.array_equal(st[..., 1] > 0.5, want["outer"])
    assert np.array_equal(np.rint(st[..., 2]).astype(int), want["take"])
    assert np.array_equal(np.rint(st[..., 3]).astype(int), key)
    gpix = frame.read("pixelated").astype(np.float64)
    if frame.textures["pixelated"][0].dtype == "f1":      # block lighting: 8-bit codes
        gpix /= 255.0
    bg = key < 0                                # the blocks of no object: coverage 0
    x = gpix[..., :3]
    if p.art.hue_shift > 0:
        x = np.where(bg[..., None], x, fills.hue_shift(x, p.art))
    if p.art.flat_fill:
        x = fills.flat_fill(x, rdither.dither(x, p.dither.replace(mode="none")),
                            want["line"], key, p.art.flat_fill)
    ref_d = np.where(bg[..., None], np.floor(np.clip(x, 0, 1) * 255 + 0.5) / 255,
                     rdither.dither(x, p.dither))
    got_d = frame.read("dithered").astype(np.float64)[..., :3]
    assert np.mean(np.any(np.abs(got_d - ref_d) > 0.5 / 255, axis=-1)) <= 0.01
    if not frame.plan.line_draw:
        return
    from pixelview.palettes import load_palette
    pal = load_palette(p.dither.palette) if p.dither.palette else None
    D = np.concatenate([got_d, (key >= 0)[..., None].astype(np.float64)], -1)
    ref_f = fills.composite_blocks(D, want, key, p.art, p.pixelate.outline_color, pal,
                                   p.dither.levels)
    got_f = frame.read("final_blocks").astype(np.float64)
    bad = np.any(np.abs(got_f[..., :3] - ref_f[..., :3]) > 1.01 / 255, axis=-1)   # a code
    assert np.mean(bad) <= 0.002, f"{bad.sum()} of {bad.size} blocks"


@pytest.fixture(scope="module")
def primitives(pipeline):
    pipeline.set_scene(primitive_scene())
    return pipeline


@pytest.mark.parametrize("case", sorted(ART_CASES))
def test_art_stages_match_the_reference(primitives, case):
    p = ChainParams().set("output", size=SIZE).apply(ART_CASES[case])
    f = primitives.render(p, RenderRequest.everything())
    assert "lines" in f.stages
    art_parity(f, p)


@pytest.mark.parametrize("case", ["perfect", "selout_palette", "block_lighting"])
def test_art_stages_on_gl33(pipeline33, case):
    pipeline33.set_scene(primitive_scene())
    p = ChainParams().set("output", size=SIZE).apply(ART_CASES[case])
    f = pipeline33.render(p, RenderRequest.everything())
    assert not pipeline33.gpu.compute
    art_parity(f, p)


def test_paper_defaults_run_no_art_stage(primitives):
    f = primitives.render(ChainParams().set("output", size=SIZE))
    assert "lines" not in f.stages
    assert not (f.plan.lines or f.plan.hue_shift or f.plan.flat_fill)


@pytest.mark.parametrize("seed", [1, 2])
def test_art_stages_on_an_image_match_the_reference_chain(pipeline, seed):
    """A 2-D image (no ids: covered blocks are one region): the frame's plan drives the float64
    chain (reference/art_chain.py) to the same final image, up to float ties."""
    from test_gpu_parity import random_image
    from pixelview.reference.chain import post_chain

    rng = np.random.default_rng(seed)
    img = random_image(rng, 150, 110)
    p = ChainParams().set("pixelate", pixel_size=3).apply(
        {"art": {"pixel_perfect": True, "line_color": "selout", "flat_fill": 2,
                 "hue_shift": 0.8}, "dither": {"palette": "pico8"}})
    f = pipeline.stylize(img, p, RenderRequest.everything())
    assert [s.name for s in f.plan.steps][-4:] == ["fills", "dither", "composite", "upscale"]
    ref = post_chain(img / 255.0, p, plan=f.plan)
    st = f.read("lines")
    assert np.array_equal(st[..., 0] > 0.5, ref["lines"]["line"])
    d = np.abs(f.read("final")[..., :3].astype(np.float64) - ref["final"][..., :3])
    assert np.mean(np.any(d > 1.01 / 255, axis=-1)) <= 0.01


def test_per_object_line_keys_match_the_reference(primitives):
    """An object's own keys (docs/objects.md): its outer lines off, another's inner lines
    off; the GPU's kept lines are the reference's with the same table."""
    from pixelview.params_objects import ObjectParams
    from pixelview.passes.objects import resolve

    items = sorted(primitives.scene.scene.items, key=lambda it: it.object_id)
    assert len(items) >= 2
    p = (ChainParams().set("output", size=SIZE).apply(ART_CASES["classes"])
         .set("art", inner_lines=True, pixel_perfect=True)
         .set_object(items[0].name, ObjectParams(outer_lines=False))
         .set_object(items[1].name, ObjectParams(inner_lines=False)))
    f = primitives.render(p, RenderRequest.everything())
    assert "lines" in f.plan.objects and f.plan.line_draw
    P = p.pixelate.pixel_size
    ids = _centres(f, "ids", P, False)
    depth = _centres(f, "depth", P, False)
    key = np.where(ids > 0, np.floor(ids + 0.5), -1).astype(np.int64)
    table = dict(enumerate(resolve(primitives.scene.scene, p), start=1))
    want = lines.line_state(f.read("outline") > 0.5, key, p.art, depth, table)
    got = f.read("lines")[..., 0] > 0.5
    assert np.array_equal(got, want["line"])
    plain = lines.line_state(f.read("outline") > 0.5, key, p.art, depth)
    assert plain["line"].sum() > want["line"].sum()         # the keys removed lines
