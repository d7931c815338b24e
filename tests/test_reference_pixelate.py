"""Block grid, block colours and outlines of the reference (spec stage 8)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.params import PixelateParams
from pixelview.reference.color import srgb_decode, srgb_encode
from pixelview.reference.pixelate import block_colors, block_grid, expand_blocks, outline_mask


def test_block_grid_partial_blocks():
    g = block_grid(10, 7, 4)
    assert (g.nbx, g.nby) == (3, 2)
    assert list(g.x0) == [0, 4, 8] and list(g.x1) == [4, 8, 10]
    assert list(g.y0) == [0, 4] and list(g.y1) == [4, 7]
    assert list(g.cx) == [2, 6, 9] and list(g.cy) == [2, 6]
    g1 = block_grid(3, 2, 8)                      # PixelSize larger than the image
    assert (g1.nbx, g1.nby) == (1, 1) and g1.cx[0] == 2 and g1.cy[0] == 1


def test_center_and_average_in_linear_light():
    rng = np.random.default_rng(0)
    C = rng.random((7, 10, 3))
    c = block_colors(C, None, PixelateParams(pixel_size=4, mode="center"))
    assert c.shape == (2, 3, 3)
    assert np.array_equal(c[1, 2], C[6, 9]) and np.array_equal(c[0, 1], C[2, 6])
    a = block_colors(C, None, PixelateParams(pixel_size=4, mode="average"))
    want = srgb_encode(srgb_decode(C[4:7, 8:10]).reshape(-1, 3).mean(axis=0))
    np.testing.assert_allclose(a[1, 2], want, atol=1e-14)
    # black and white halves average to the light of mid grey, not to sRGB 0.5
    bw = np.zeros((2, 2, 3))
    bw[:, 1] = 1.0
    m = block_colors(bw, None, PixelateParams(pixel_size=2, mode="average"))[0, 0, 0]
    assert abs(m - srgb_encode(0.5)) < 1e-12 and m > 0.7


def test_edge_aware_does_not_mix_two_sides_of_an_edge():
    P = 6
    C = np.zeros((P, P, 3))
    C[:, :2] = 1.0                                # bright stripe on the left
    C[:, 3:] = 0.2
    edges = np.zeros((P, P), dtype=bool)
    edges[:, 2] = True                            # the edge column
    out = block_colors(C, edges, PixelateParams(pixel_size=P, mode="edge_aware"))
    np.testing.assert_allclose(out[0, 0], 0.2, atol=1e-12)   # the centre (3, 3) is dark
    avg = block_colors(C, edges, PixelateParams(pixel_size=P, mode="average"))
    assert avg[0, 0, 0] > 0.3                     # plain average mixes


def test_edge_aware_seed_rule_and_all_edge_block():
    P = 5
    C = np.zeros((P, P, 3))
    C[:2] = 0.9                                    # top rows bright
    C[3:] = 0.1
    edges = np.zeros((P, P), dtype=bool)
    edges[2, :] = True                             # the centre row (centre (2, 2)) is edge
    # nearest non-edge pixels to (2, 2): (2, 1) and (2, 3) at distance 1: row-major first is
    # (x=2, y=1), in the bright part
    out = block_colors(C, edges, PixelateParams(pixel_size=P, mode="edge_aware"))
    np.testing.assert_allclose(out[0, 0], 0.9, atol=1e-12)
    allE = np.ones((P, P), dtype=bool)
    C2 = np.random.default_rng(1).random((P, P, 3))
    out = block_colors(C2, allE, PixelateParams(pixel_size=P, mode="edge_aware"))
    assert np.array_equal(out[0, 0], C2[2, 2])
    # no edges: edge_aware is the average
    a = block_colors(C2, np.zeros((P, P), bool), PixelateParams(pixel_size=P, mode="edge_aware"))
    b = block_colors(C2, None, PixelateParams(pixel_size=P, mode="average"))
    np.testing.assert_allclose(a, b, atol=1e-14)


def test_edge_aware_is_4_connected_within_the_block():
    P = 4
    C = np.random.default_rng(2).random((8, 8, 3))
    edges = np.zeros((8, 8), dtype=bool)
    # a diagonal wall in block (0, 0) cutting the corner (0, 0) off: 4-connectivity stops at
    # diagonals of edge pixels
    edges[0, 1] = edges[1, 0] = True
    out = block_colors(C, edges, PixelateParams(pixel_size=P, mode="edge_aware"))
    mask = np.ones((4, 4), dtype=bool)
    mask[0, 0] = mask[0, 1] = mask[1, 0] = False
    want = srgb_encode(srgb_decode(C[:4, :4][mask]).mean(axis=0))
    np.testing.assert_allclose(out[0, 0], want, atol=1e-14)
    # the neighbouring block is not affected by the first one's edges
    want01 = srgb_encode(srgb_decode(C[:4, 4:8]).reshape(-1, 3).mean(axis=0))
    np.testing.assert_allclose(out[0, 1], want01, atol=1e-14)


def test_outline_mask_uses_the_refined_point_and_dilates():
    W, H, P = 12, 8, 4
    edges = np.zeros((H, W), dtype=bool)
    sp = np.zeros((H, W, 2))
    edges[1, 3] = True
    sp[1, 3] = (0.6, 0.0)                          # 3 + 0.6 + 0.5 = 4.1 -> block 1
    m = outline_mask(edges, sp, P, W, H, 1)
    assert m.shape == (2, 3) and m.sum() == 1 and m[0, 1]
    sp[1, 3] = (0.4, 0.0)                          # 3.9 -> block 0
    assert outline_mask(edges, sp, P, W, H, 1)[0, 0]
    assert outline_mask(edges, None, P, W, H, 1)[0, 0]
    # refined points beyond the image are clamped to the grid
    e2 = np.zeros((H, W), dtype=bool)
    e2[7, 11] = True
    sp2 = np.zeros((H, W, 2))
    sp2[7, 11] = (0.5, 0.5)
    assert outline_mask(e2, sp2, P, W, H, 1)[1, 2]
    # width 2 dilates by one block in the 8-neighbourhood
    e3 = np.zeros((20, 20), dtype=bool)
    e3[10, 10] = True
    m3 = outline_mask(e3, None, 4, 20, 20, 2)
    assert m3.sum() == 9 and m3[1:4, 1:4].all()
    assert not outline_mask(np.zeros((H, W), bool), None, P, W, H, 3).any()


@pytest.mark.parametrize("shape,P", [((1, 1), 4), ((1, 9), 2), ((9, 1), 3), ((3, 5), 64)])
def test_tiny_images(shape, P):
    rng = np.random.default_rng(0)
    C = rng.random(shape + (3,))
    edges = rng.random(shape) < 0.5
    for mode in ("center", "average", "edge_aware"):
        out = block_colors(C, edges, PixelateParams(pixel_size=P, mode=mode))
        assert out.shape == (-(-shape[0] // P), -(-shape[1] // P), 3)
        assert np.all(np.isfinite(out)) and np.all((0 <= out) & (out <= 1 + 1e-12))
    full = expand_blocks(out, shape[1], shape[0], P)
    assert full.shape == shape + (3,)
