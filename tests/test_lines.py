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


def thinned2(mask, key=None, outer=None):
    mask = np.asarray(mask, bool)
    key = np.where(mask, 1, -1) if key is None else key
    return lines.thin(mask, key, outer=outer, two_wide=True)


def shown(key, take):
    """The region each block shows after the thinning (a removed block: its take side's)."""
    out = key.copy()
    for y, x in zip(*np.nonzero(take >= 0)):
        dy, dx = lines.N4[take[y, x]]
        out[y, x] = key[y + dy, x + dx]
    return out


def assert_regions_kept(line0, key, line1, take):
    """Every region's 4-connected components (its non-line blocks) the same before and after,
    and no block showing an object gains a background 4-neighbour it did not have."""
    from scipy import ndimage
    after = shown(key, take)
    for r in np.unique(key):
        n0 = ndimage.label(~line0 & (key == r))[1]
        n1 = ndimage.label(~line1 & (after == r))[1]
        assert n0 == n1, f"region {r}: {n0} -> {n1} components"

    def exposed(line, k):
        fill, bg = ~line & (k >= 0), ~line & (k < 0)
        return fill & (M._neighbour(bg, 0, 1, False) | M._neighbour(bg, 0, -1, False)
                       | M._neighbour(bg, 1, 0, False) | M._neighbour(bg, -1, 0, False))
    assert not np.any(exposed(line1, after) & ~exposed(line0, key))


@pytest.mark.parametrize("x0", [3, 4])
def test_a_two_wide_bar_becomes_one_line(x0):
    """A thin part drawn as lines on both sides (a spider's leg): one column goes to the
    background, the other stays whole, at either column parity."""
    m = np.zeros((12, 9), bool)
    m[1:11, x0:x0 + 2] = True
    key = np.where(m, 1, -1)
    assert M.l_corners(m).sum() == m.sum()
    t, take = thinned2(m, key)
    assert M.l_corners(t).sum() == 0
    assert t.sum() == 10 and t[1:11].any(axis=1).all() and np.count_nonzero(t.any(axis=0)) == 1
    assert_topology_kept(m, t)
    assert_regions_kept(m, key, t, take)
    assert np.all(shown(key, take)[m & ~t] == -1)     # the removed column shows background
    assert thinned(m, key)[m].sum() > t.sum()         # the L-corner rule alone keeps more


def test_a_two_wide_outline_between_fill_and_background_stays_closed():
    """An object whose outline is two blocks thick on one side: one of the two goes, and no
    fill block touches the background."""
    key = np.full((10, 12), -1, np.int64)
    key[2:8, 2:10] = 1
    m = np.zeros(key.shape, bool)
    m[2, 2:10] = m[7, 2:10] = m[2:8, 2] = m[2:8, 9] = True
    m[3, 3:9] = True                         # the top side two blocks thick
    t, take = thinned2(m, key)
    assert_topology_kept(m, t)
    assert_regions_kept(m, key, t, take)
    assert t[2:4, 3:9].sum(axis=0).tolist() == [1] * 6   # one block across
    # the top row went to the background but for its end, which the right side's line
    # continues (a run three blocks down): that one T stays
    assert M.l_corners(t).sum() == 1 and M.l_corners(thinned(m, key)).sum() > 1


def test_an_inner_line_beside_a_silhouette_line_gives_way():
    key = np.full((8, 12), -1, np.int64)
    key[2:8, :] = 1
    m = np.zeros(key.shape, bool)
    m[2, 1:11] = True                        # outer: on the object, against the background
    m[3, 1:11] = True                        # inner: a crease just below it
    outer = np.zeros(key.shape, bool)
    outer[2] = True
    t, take = thinned2(m, key, outer)
    assert t[2, 2:10].all() and not t[3, 2:10].any()
    assert_regions_kept(m, key, t, take)
    t2, _ = thinned2(m, key, ~outer & m)     # the classes swapped: the outer row stays
    assert t2[3, 2:10].all() and not t2[2, 2:10].any()


def test_runs_three_wide_and_wider_outlines_are_left_alone():
    m = np.zeros((12, 10), bool)
    m[1:11, 3:6] = True                      # three across: only its ends are rounded
    t, _ = thinned2(m)
    assert t[3:9, 3:6].all()
    bar = np.zeros((12, 9), bool)
    bar[1:11, 3:5] = True
    key = np.where(bar, 1, -1)
    wide = lines.line_state(bar, key, PERFECT, outline_width=2)
    assert np.array_equal(wide["line"], thinned(bar, key))     # only the L-corner rule
    assert wide["line"].sum() > 10
    assert lines.line_state(bar, key, PERFECT)["line"].sum() == 10


@pytest.mark.parametrize("seed", range(4))
def test_random_thick_lines_keep_their_topology_with_the_two_wide_rule(seed):
    """Random walks two blocks wide over two objects and the background: lines, regions and
    the silhouette as in ``assert_topology_kept`` / ``assert_regions_kept``."""
    rng = np.random.default_rng(seed)
    m = np.zeros((40, 40), bool)
    for _ in range(4):
        y, x = rng.integers(3, 36, 2)
        for _ in range(50):
            m[y:y + 2, x:x + 2] |= rng.random() < 0.7
            m[y, x] = True
            d = [(0, 1), (0, -1), (1, 0), (-1, 0)][rng.integers(4)]
            y, x = np.clip(y + d[0], 1, 37), np.clip(x + d[1], 1, 37)
    key = np.full(m.shape, -1, np.int64)
    key[5:35, 5:20] = 1
    key[5:35, 20:35] = 2
    outer = rng.random(m.shape) < 0.5
    t, take = thinned2(m, key, outer)
    assert M.lines_8_components(t) == M.lines_8_components(m)
    assert not np.any(t & ~m)
    assert_regions_kept(m, key, t, take)
    assert M.l_corners(t).sum() < M.l_corners(m).sum()
    sh = shown(key, take)
    assert np.all(key[take >= 0] != sh[take >= 0])        # a take only where the region changes
    for y, x in zip(*np.nonzero(take >= 0)):              # ... to a block showing its own
        dy, dx = lines.N4[take[y, x]]
        assert take[y + dy, x + dx] < 0 and not t[y + dy, x + dx]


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


def test_selout_runs_take_one_colour_along_a_line():
    """uniform_runs: a block whose colour no line 4-neighbour shares takes the colour of one
    that keeps its own, a two-block run of two colours takes the darker, a diagonal line's
    blocks (no line 4-neighbour) keep theirs."""
    A, B, C = (0.2, 0.2, 0.4), (0.6, 0.3, 0.3), (0.1, 0.1, 0.1)
    run = {(0, 0): A, (0, 1): A, (0, 2): B, (0, 3): A, (0, 4): C}
    out = fills.uniform_runs(run)
    # B's left neighbour keeps A (A beside it); A at (0, 3) and C share no colour with a
    # neighbour that keeps its own: the darkest of each block and its neighbours, C
    assert [out[(0, i)] for i in range(5)] == [A, A, A, C, C]
    pair = fills.uniform_runs({(5, 5): A, (6, 5): B})
    assert pair[(5, 5)] == pair[(6, 5)] == A         # the darker of the two
    diag = {(i, i): (A, B, C)[i % 3] for i in range(6)}
    assert fills.uniform_runs(diag) == diag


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


REAL = ("luanti_spider", "SimpleMorph")


@pytest.mark.parametrize("name", REAL)
def test_the_thinning_on_real_models_matches_and_keeps_the_topology(pipeline, name):
    """The clean style on a shared animated model whose lines meet (the spider's two-wide
    legs, SimpleMorph's): the GPU's line state is the reference's, and against the lines
    before the thinning every line's 8-connectivity, every region's 4-connectivity and the
    silhouette are kept, with fewer L-corners."""
    from loader_util import MODELS
    from pixelview.scene.readers.load import load_scene
    from pixelview.styles import apply_style

    path = next((MODELS / "animated" / name).rglob("*.gl[tb]*"))
    pipeline.set_scene(load_scene(path))
    p = apply_style("clean").set("output", size=(128, 128)) \
        .set("pixelate", pixel_size=2)
    f = pipeline.render(p, RenderRequest.everything())
    art_parity(f, p)
    ids = _centres(f, "ids", 2, False)
    depth = _centres(f, "depth", 2, False)
    key = np.where(ids > 0, np.floor(ids + 0.5), -1).astype(np.int64)
    outline = f.read("outline") > 0.5
    before = lines.line_state(outline, key, p.art.replace(pixel_perfect=False), depth)["line"]
    st = lines.line_state(outline, key, p.art, depth)
    assert M.lines_8_components(st["line"]) == M.lines_8_components(before)
    assert not np.any(st["line"] & ~before)
    assert_regions_kept(before, key, st["line"], st["take"])
    assert M.l_corners(st["line"]).sum() < M.l_corners(before).sum()
    off = lines.thin(before, key)[0]                  # the L-corner rule alone
    assert M.l_corners(st["line"]).sum() <= M.l_corners(off).sum()
