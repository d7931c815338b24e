"""Invariants of the reference edge stages (``pixelview.reference.edges``): spec stages 2-7b."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from pixelview.params import EdgeParams
from pixelview.reference import edges as E
from pixelview.reference.synthetic import disk_coverage

EQ6 = np.array([[0.0751136, 0.1238414, 0.0751136],
                [0.1238414, 0.2041799, 0.1238414],
                [0.0751136, 0.1238414, 0.0751136]])


def test_grayscale_is_mean_rgb_on_255_scale():
    C = np.array([[[1.0, 0.0, 0.0], [0.2, 0.4, 0.9]]])
    np.testing.assert_allclose(E.grayscale(C), [[85.0, 127.5]], rtol=0, atol=1e-12)


def test_gaussian_kernel_equals_eq6():
    k = E.gaussian_kernel(3, 1.0)
    assert np.max(np.abs(k - EQ6)) < 1e-7
    # the paper's 7 digits are truncated, not rounded (centre 0.20417996 is printed 0.2041799)
    assert np.array_equal(np.floor(k * 1e7) / 1e7, EQ6)
    assert abs(k.sum() - 1.0) < 1e-15


@pytest.mark.parametrize("size,sigma", [(1, 1.0), (5, 0.7), (7, 2.0), (15, 10.0)])
def test_gaussian_kernel_normalised_symmetric_separable(size, sigma):
    k = E.gaussian_kernel(size, sigma)
    assert k.shape == (size, size)
    assert abs(k.sum() - 1.0) < 1e-14
    np.testing.assert_allclose(k, k.T, atol=0)
    np.testing.assert_allclose(k, k[::-1, ::-1], atol=0)
    g1 = k.sum(axis=0)
    np.testing.assert_allclose(np.outer(g1, g1), k, atol=1e-15)
    c = size // 2
    assert k[c, c] == k.max()


def test_blur_keeps_a_constant_image_exactly_and_replicates_the_border():
    g = np.full((6, 9), 123.4)
    b = E.gaussian_blur(g, 3, 1.0)
    assert np.all(b == b[0, 0]) and abs(b[0, 0] - 123.4) < 1e-12   # one value everywhere
    # a single bright column at the border: replicate makes the outside equal to the border
    img = np.zeros((5, 5))
    img[:, 0] = 100.0
    b = E.gaussian_blur(img, 3, 1.0)
    w = E.gaussian_kernel(3, 1.0).sum(axis=0)   # 1-D weights
    np.testing.assert_allclose(b[2, 0], 100.0 * (w[0] + w[1]), rtol=1e-14)
    np.testing.assert_allclose(b[2, 1], 100.0 * w[0], rtol=1e-14)


def test_blur_size1_copies_and_round8_rounds_half_up_and_clamps():
    g = np.array([[2.5, -3.0, 254.49999, 300.0, 0.49999]])
    assert np.array_equal(E.gaussian_blur(g, 1, 1.0), g)
    assert np.array_equal(E.gaussian_blur(g, 1, 1.0, round8=True), [[3, 0, 254, 255, 0]])


def test_sobel_of_a_ramp():
    a, b = 1.75, -0.5
    yy, xx = np.mgrid[0:7, 0:9].astype(float)
    gx, gy = E.sobel(a * xx + b * yy + 10.0)
    np.testing.assert_allclose(gx[1:-1, 1:-1], 8 * a, atol=1e-12)
    np.testing.assert_allclose(gy[1:-1, 1:-1], 8 * b, atol=1e-12)
    # replicate border halves the central difference on the border columns / rows
    np.testing.assert_allclose(gx[1:-1, 0], 4 * a, atol=1e-12)
    np.testing.assert_allclose(gy[0, 1:-1], 4 * b, atol=1e-12)
    np.testing.assert_allclose(E.magnitude(gx, gy)[3, 4], 8 * np.hypot(a, b), rtol=1e-14)


def test_sobel_orientation_y_down():
    img = np.zeros((5, 5))
    img[3:, :] = 100.0            # brighter downwards
    gx, gy = E.sobel(img)
    assert np.all(gy[2, :] > 0) and np.all(gx == 0)


def test_flat_image_has_no_edges_and_no_nan():
    for canny_8bit in (False, True):
        st = E.canny(np.full((12, 17), 77.7), EdgeParams(low=0.0, high=0.0,
                                                         canny_8bit=canny_8bit))
        assert not st["edges"].any()
        for k, v in st.items():
            assert np.all(np.isfinite(np.asarray(v, dtype=float))), k
        assert np.all(st["subpixel"] == 0)


def test_disk_edges_lie_in_its_ring():
    W = H = 48
    cx, cy, R = 23.3, 24.6, 14.0
    img = 40.0 + 160.0 * disk_coverage(W, H, cx, cy, R, n=8)
    st = E.canny(img, EdgeParams())
    ys, xs = np.nonzero(st["edges"])
    assert len(xs) > 2 * np.pi * R          # a closed ring, not a few dots
    r = np.hypot(xs - cx, ys - cy)
    assert np.max(np.abs(r - R)) <= 1.5
    # refined points are closer still
    sp = st["subpixel"]
    rr = np.hypot(xs + sp[ys, xs, 0] - cx, ys + sp[ys, xs, 1] - cy)
    assert np.mean(np.abs(rr - R)) < np.mean(np.abs(r - R))
    # every 15-degree sector of the ring holds edge pixels
    sectors = np.floor((np.degrees(np.arctan2(ys - cy, xs - cx)) + 180) / 15).astype(int)
    assert set(sectors % 24) == set(range(24))


def _bfs(cand, strong):
    H, W = cand.shape
    out = np.zeros_like(cand)
    q = deque(zip(*np.nonzero(strong)))
    for y, x in q:
        out[y, x] = True
    while q:
        y, x = q.popleft()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                v, u = y + dy, x + dx
                if 0 <= v < H and 0 <= u < W and cand[v, u] and not out[v, u]:
                    out[v, u] = True
                    q.append((v, u))
    return out


@pytest.mark.parametrize("seed,shape,density", [(0, (40, 50), 0.45), (1, (1, 60), 0.6),
                                                 (2, (60, 1), 0.6), (3, (30, 30), 0.6),
                                                 (4, (25, 70), 0.35)])
def test_hysteresis_equals_bfs_flood_fill(seed, shape, density):
    rng = np.random.default_rng(seed)
    v = np.where(rng.random(shape) < density, rng.uniform(50, 100, shape),
                 rng.uniform(0, 50, shape))
    low, high = 50.0, 95.0
    got = E.hysteresis(v, low, high)
    want = _bfs(v > low, v > high)
    assert got.any() and not got.all()
    assert np.array_equal(got, want)
    assert np.array_equal(E.hysteresis(v, high, low), want)        # swapped thresholds


def test_hysteresis_passes_grow_one_ring_per_pass_and_converge():
    rng = np.random.default_rng(7)
    v = np.where(rng.random((30, 40)) < 0.6, 60.0, 0.0)
    v[15, 20] = 99.0
    exact = E.hysteresis(v, 50, 90)
    cand, strong = v > 50, v > 90
    one = E.hysteresis(v, 50, 90, passes=1)
    from scipy.ndimage import binary_dilation
    assert np.array_equal(one, strong | (cand & binary_dilation(strong, np.ones((3, 3)))))
    prev = strong
    for n in (1, 2, 4, 8):
        e = E.hysteresis(v, 50, 90, passes=n)
        assert np.all(e <= exact) and np.all(prev <= e)
        prev = e
    assert np.array_equal(E.hysteresis(v, 50, 90, passes=10_000), exact)


def _nms1(mag_row, gx, gy, axis="x"):
    m = np.asarray(mag_row, dtype=float)[None, :] if axis == "x" else \
        np.asarray(mag_row, dtype=float)[:, None]
    return E.nms(np.full(m.shape, gx), np.full(m.shape, gy), m, 0.0, 1.0) > 0


def test_nms_opencv_tie_rules():
    # horizontal: m > left and m >= right -> the left one of a plateau survives
    assert list(_nms1([0, 5, 5, 0], 1.0, 0.0)[0]) == [False, True, False, False]
    # vertical: m > up and m >= down -> the upper one survives
    assert list(_nms1([0, 5, 5, 0], 0.0, 1.0, axis="y")[:, 0]) == [False, True, False, False]
    # diagonal: both strict -> a diagonal plateau keeps nothing
    m = np.diag([5.0, 5.0, 5.0])
    keep = E.nms(np.ones((3, 3)), np.ones((3, 3)), m, 0.0, 1.0) > 0
    assert not keep[1, 1]
    # gx * gy < 0 uses the other diagonal: the same plateau is no tie there
    keep = E.nms(-np.ones((3, 3)), np.ones((3, 3)), m, 0.0, 1.0) > 0
    assert keep[1, 1]
    # outside the image counts as magnitude 0
    assert E.nms(np.ones((1, 1)), np.zeros((1, 1)), np.full((1, 1), 5.0), 0.0, 1.0)[0, 0] == 5.0


def test_nms_sector_boundaries_use_opencv_constants():
    # ay * 32768 == ax * 13573 exactly is not horizontal (strict <): judged diagonally
    gx, gy = 32768.0, 13573.0
    m = np.zeros((3, 3))
    m[1, 1] = 10.0
    m[1, 0] = 20.0                 # a larger left neighbour would kill a horizontal pixel
    keep = E.nms(np.full((3, 3), gx), np.full((3, 3), gy), m, 0.0, 1.0) > 0
    assert keep[1, 1]
    keep = E.nms(np.full((3, 3), gx), np.full((3, 3), gy - 1), m, 0.0, 1.0) > 0
    assert not keep[1, 1]          # one less: horizontal
    # vertical boundary: ay * 32768 == ax * (13573 + 65536) is diagonal, above it vertical
    gx, gy = 32768.0, 13573.0 + 65536.0
    m = np.zeros((3, 3))
    m[1, 1] = 10.0
    m[0, 1] = 20.0                 # larger upper neighbour kills a vertical pixel
    assert E.nms(np.full((3, 3), gx), np.full((3, 3), gy), m, 0.0, 1.0)[1, 1] > 0
    assert E.nms(np.full((3, 3), gx), np.full((3, 3), gy + 1), m, 0.0, 1.0)[1, 1] == 0


def test_nms_thresholds_and_integer_mode_agree_with_float_on_integer_gradients():
    rng = np.random.default_rng(3)
    img = E.gaussian_blur(rng.integers(0, 256, (40, 40)).astype(float), 3, 1.0, round8=True)
    gx, gy = E.sobel(img)
    m = E.magnitude(gx, gy)
    for low, high in ((40, 100), (100, 40), (12.5, 13.5)):
        a = E.nms(gx, gy, m, low, high)
        b = E.nms(gx, gy, m, low, high, integer=True)
        assert np.array_equal(a, b)
        assert np.all((a == 0) | (a > min(low, high)))
        assert np.array_equal(E.hysteresis(a, low, high),
                              E.hysteresis(b, low, high, integer=True))
    with pytest.raises(ValueError):
        E.nms(gx + 0.5, gy, m, 1, 2, integer=True)


def test_subpixel_recovers_a_parabola_vertex_and_guards():
    # magnitudes of a parabola with its vertex at x = 4.3 along x
    x = np.arange(9, dtype=float)
    m = (100.0 - (x - 4.3) ** 2)[None, :].repeat(3, axis=0)
    gx, gy = np.ones_like(m), np.zeros_like(m)
    e = np.zeros_like(m, dtype=bool)
    e[1, 4] = True
    sp = E.subpixel(gx, gy, m, e)
    assert abs(sp[1, 4, 0] - 0.3) < 1e-12 and sp[1, 4, 1] == 0
    assert np.all(sp[~e] == 0)
    # the same along y (|gy| > |gx|)
    sp = E.subpixel(gy.T, gx.T, m.T, e.T)
    assert abs(sp[4, 1, 1] - 0.3) < 1e-12 and sp[4, 1, 0] == 0
    # no peak (flat or convex) -> 0; far vertex clamped to 0.5
    assert E.parabola_vertex(5.0, 5.0, 5.0) == 0.0
    assert E.parabola_vertex(5.0, 4.0, 5.0) == 0.0
    assert E.parabola_vertex(1.0, 10.0, 10.0 - 1e-9) == pytest.approx(0.5, abs=1e-6)
    assert E.parabola_vertex(0.0, 1.0, 3.0) == 0.0            # convex: no peak
    assert E.parabola_vertex(0.0, 3.0, 3.5) == 0.5            # vertex at 0.7: clamped
    assert E.parabola_vertex(3.5, 3.0, 0.0) == -0.5
    assert E.parabola_vertex(0.0, 3.0, 2.9) == pytest.approx(0.5 * 2.9 / 3.1, abs=1e-15)
    # |gx| == |gy| refines along x
    e2 = np.ones((3, 3), dtype=bool)
    sp = E.subpixel(np.ones((3, 3)), np.ones((3, 3)), np.array([[1.0, 3.0, 2.0]] * 3), e2)
    assert np.all(sp[..., 1] == 0) and sp[1, 1, 0] > 0


@pytest.mark.parametrize("shape", [(1, 1), (1, 9), (9, 1), (2, 2), (3, 1)])
def test_tiny_images_are_finite(shape):
    rng = np.random.default_rng(0)
    for canny_8bit in (False, True):
        st = E.canny(rng.uniform(0, 255, shape), EdgeParams(low=1.0, high=2.0,
                                                            canny_8bit=canny_8bit))
        for k, v in st.items():
            assert np.asarray(v).shape[:2] == shape, k
            assert np.all(np.isfinite(np.asarray(v, dtype=float))), k


def test_geometry_edges_depth_background_ids_normals():
    p = EdgeParams(depth_threshold=0.05, normal_threshold=30.0)
    H, W = 4, 6
    z = np.full((H, W), 2.0)
    z[:, 3:] = 3.0                         # a depth step between columns 2 and 3
    n = np.zeros((H, W, 3))
    n[..., 2] = 1.0
    ids = np.ones((H, W), dtype=int)
    e = E.geometry_edges(z, n, ids, p)
    assert np.array_equal(np.nonzero(e.any(axis=0))[0], [2])     # on the nearer side only
    assert e[:, 2].all()
    z2 = z.copy()
    z2[:, 3:] = 2.05                       # below the relative threshold: no edge
    assert not E.geometry_edges(z2, n, ids, p).any()
    # background counts as a jump; the edge goes on the covered pixel
    zb = np.full((H, W), 2.0)
    zb[:, :2] = 0.0
    eb = E.geometry_edges(zb, n, ids, p)
    assert eb[:, 2].all() and not eb[:, :2].any() and not eb[:, 3:].any()
    # an object-id change at equal depth: on the pixel itself (left / upper)
    ids2 = ids.copy()
    ids2[2:, :] = 2
    ei = E.geometry_edges(np.full((H, W), 2.0), n, ids2, p)
    assert ei[1, :].all() and ei.sum() == W
    assert not E.geometry_edges(np.full((H, W), 2.0), n, ids2,
                                p.replace(object_ids=False)).any()
    # a normal crease of 40 degrees > 30 makes an edge, 20 degrees does not
    for deg, want in ((40.0, True), (20.0, False)):
        nn = n.copy()
        a = np.radians(deg)
        nn[:, 3:] = (np.sin(a), 0.0, np.cos(a))
        en = E.geometry_edges(np.full((H, W), 2.0), nn, ids, p)
        assert en[:, 2].all() == want and en.sum() == (H if want else 0)
