"""Issue 20's line topology beyond the L-corner rule (docs/lines.md): the two-wide rule on
synthetic shapes with known answers and on shared animated models (GPU against the float64
twin, every line's 8-connectivity and every region's 4-connectivity before and after), the
sel-out colour along a line, and the orphans-off-diagonal-lines metric."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.bench import art_metrics as M
from pixelview.chain.request import RenderRequest
from pixelview.params_art import ArtParams
from pixelview.reference import fills, lines

from test_lines import _centres, art_parity, assert_topology_kept, thinned

PERFECT = ArtParams(pixel_perfect=True)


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


def test_orphans_off_diagonal_lines_leave_out_only_one_pixel_diagonals():
    """A diamond drawn with a one-pixel 45-degree outline around a flat fill: every outline
    pixel is a 4-neighbour orphan and a diagonal line pixel, so the second column is 0; a speck
    in the fill and a lone line pixel (no line neighbour at all) still count."""
    n = 15
    yy, xx = np.mgrid[0:n, 0:n]
    d = np.abs(yy - 7) + np.abs(xx - 7)
    rgba = np.zeros((n, n, 4), np.uint8)
    rgba[d <= 6] = (200, 150, 100, 255)
    lines_m = d == 6
    rgba[lines_m] = (40, 30, 20, 255)
    m = M.sprite_metrics(rgba, lines_m)
    assert m["orphans"] == m["diagonal_orphans"] == lines_m.sum()
    assert M.diagonal_line(lines_m).sum() == lines_m.sum()
    rgba[7, 7] = (10, 200, 10, 255)                  # a speck in the fill
    rgba[0, 0] = (40, 30, 20, 255)                   # a lone line pixel
    lines_m[0, 0] = True
    s = M.summary([M.sprite_metrics(rgba, lines_m)])
    opaque = (rgba[..., 3] > 0).sum()
    assert s["off_diagonal_pct"] == pytest.approx(100.0 * 2 / opaque)
    straight = np.zeros((5, 5), bool)
    straight[2, :] = True
    assert not M.diagonal_line(straight).any()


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
