"""Reference lighting (spec stage 0 positions, stage 1 eq. 1-3 and 3.1.4, guards) and colour."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

from pixelview.params import LightingParams
from pixelview.reference.color import LUMA, display_image, srgb_decode, srgb_encode
from pixelview.reference.lighting import light_intensities, reconstruct_positions, shade


def one(albedo, normal, p, q, I=1.0, Ip=1.0, params=None, ortho=False, cov=True, R=1.0):
    """Shade a single pixel."""
    a = lambda v: np.asarray(v, dtype=float).reshape(1, 1, 3)
    return shade(a(albedo), a(normal), a(p), np.array([[cov]]), np.asarray(q, float).reshape(1, 3),
                 [I], [Ip], params or LightingParams(), ortho, R)[0, 0]


def test_head_on_light():
    P = LightingParams(N=0.64, Ks=0.4, M=0.5, ambient=0.1)
    kd = np.array([0.2, 0.5, 0.8])
    lit = one(kd, (0, 0, 1), (0, 0, -2), (0, 0, 0), I=4.0, Ip=2.0, params=P)
    # r^2 = 4, cos(theta) = 1, H = n -> cos(alpha) = 1
    np.testing.assert_allclose(lit, 0.1 * kd + 0.8 * kd * 1.0 + 0.5 * 0.4 * 2.0, atol=1e-14)


def test_eq1_lambert_and_half_lambert_at_grazing_and_45_degrees():
    P = LightingParams(N=1.0, Ks=0.0, ambient=0.0)
    kd = np.ones(3)
    # light at 90 degrees from the normal: Lambert 0, half-Lambert (0.5 * 0 + 0.5)^2 = 0.25
    assert np.all(one(kd, (0, 0, 1), (0, 0, -2), (2, 0, -2), I=4.0, params=P) == 0)
    hl = one(kd, (0, 0, 1), (0, 0, -2), (2, 0, -2), I=4.0, params=P.replace(half_lambert=True))
    np.testing.assert_allclose(hl, 0.25, atol=1e-14)
    # 45 degrees, r^2 = 2
    lit = one(kd, (0, 0, 1), (0, 0, -2), (1, 0, -1), I=1.0, params=P)
    np.testing.assert_allclose(lit, (1 / 2) * math.cos(math.pi / 4), atol=1e-14)


def test_eq2_alpha_normal_versus_view():
    P = LightingParams(N=0.0, Ks=1.0, M=1.0, beta=8.0, ambient=0.0)
    t30, t60 = math.radians(30), math.radians(60)
    n = (math.sin(t30), 0, math.cos(t30))
    p = (0.0, 0.0, -2.0)                                   # v = (0, 0, 1)
    q = (p[0] + 3 * math.sin(t60), 0, p[2] + 3 * math.cos(t60))   # l at 60 degrees
    # H is at 30 degrees: n.H = 1, v.H = cos 30
    ln = one(np.ones(3), n, p, q, Ip=1.0, params=P)
    lv = one(np.ones(3), n, p, q, Ip=1.0, params=P.replace(alpha="view"))
    np.testing.assert_allclose(ln, 1.0, atol=1e-12)
    np.testing.assert_allclose(lv, math.cos(t30) ** 8, atol=1e-12)


def test_no_highlight_from_a_light_behind_the_surface_and_ambient():
    P = LightingParams(Ks=1.0, beta=1.0, ambient=0.25)
    kd = np.array([0.4, 0.4, 0.4])
    lit = one(kd, (0, 0, 1), (0, 0, -2), (0, 0, -5), params=P)
    np.testing.assert_allclose(lit, 0.25 * kd, atol=1e-15)


def test_guards_are_finite_and_follow_the_spec():
    P = LightingParams(Ks=1.0, M=1.0, N=1.0, ambient=0.0)
    # light exactly on the surface: r^2 clamped, l^ = n
    lit = one(np.ones(3), (0, 0, 1), (0, 0, -2), (0, 0, -2), I=1.0, params=P, R=10.0)
    assert np.all(np.isfinite(lit))
    np.testing.assert_allclose(lit, 1.0 / (1e-3 * 10.0) ** 2 + 1.0, rtol=1e-12)
    # l + v = 0 (light straight behind the point seen from the eye), back-facing normal so
    # that n.l > 0: H = n, cos(alpha) = 1
    lit = one(np.zeros(3), (0, 0, -1), (0, 0, -2), (0, 0, -3), Ip=1.0, params=P)
    np.testing.assert_allclose(lit, 1.0, atol=1e-14)
    # zero normal: n = v
    a = one(np.ones(3), (0, 0, 0), (0, 0, -2), (0, 0, 0), params=P)
    b = one(np.ones(3), (0, 0, 1), (0, 0, -2), (0, 0, 0), params=P)
    np.testing.assert_allclose(a, b, atol=0)
    nan = one(np.ones(3), (np.nan, 0, 0), (0, 0, -2), (0, 0, 0), params=P)
    np.testing.assert_allclose(nan, b, atol=0)


def test_pow_zero_zero_is_one():
    # n.l > 0 but n.H = 0: cos(alpha) = 0; beta = 0 gives 1, beta > 0 gives 0
    n = (1 / math.sqrt(2), 0, -1 / math.sqrt(2))
    p, q = (0, 0, -2), (1, 0, -2)                          # v = (0, 0, 1), l^ = (1, 0, 0)
    P0 = LightingParams(N=0.0, Ks=1.0, M=1.0, beta=0.0, ambient=0.0)
    np.testing.assert_allclose(one(np.ones(3), n, p, q, params=P0), 1.0, atol=1e-12)
    assert np.all(one(np.ones(3), n, p, q, params=P0.replace(beta=32.0)) == 0.0)


def test_orthographic_view_vector_and_background():
    P = LightingParams(N=0.0, Ks=1.0, beta=64.0, ambient=0.0)
    # off-centre point with the light straight in front of it: perspective v tilts, ortho not
    lit_o = one(np.ones(3), (0, 0, 1), (3, 0, -2), (3, 0, 5), params=P, ortho=True)
    lit_p = one(np.ones(3), (0, 0, 1), (3, 0, -2), (3, 0, 5), params=P, ortho=False)
    np.testing.assert_allclose(lit_o, 1.0, atol=1e-14)
    assert np.all(lit_p < 0.9)
    assert np.all(one(np.ones(3), (0, 0, 1), (0, 0, -2), (0, 0, 0), cov=False) == 0)


def test_lights_add_up():
    P = LightingParams()
    rng = np.random.default_rng(0)
    H, W = 4, 5
    kd = rng.random((H, W, 3))
    n = rng.normal(size=(H, W, 3))
    pos = reconstruct_positions(rng.uniform(1, 3, (H, W)), 40.0, W / H)
    cov = np.ones((H, W), bool)
    q = rng.normal(size=(3, 3)) * 4
    I, Ip = rng.random(3), rng.random(3)
    total = shade(kd, n, pos, cov, q, I, Ip, P, False, 1.0)
    parts = sum(shade(kd, n, pos, cov, q[i:i + 1], I[i:i + 1], Ip[i:i + 1],
                      P.replace(ambient=0.0), False, 1.0) for i in range(3))
    np.testing.assert_allclose(total, parts + P.ambient * kd, atol=1e-13)
    assert np.all(np.isfinite(total))


def test_reconstruct_positions_projects_back():
    H, W, fov = 6, 9, 50.0
    rng = np.random.default_rng(1)
    z = rng.uniform(1, 10, (H, W))
    p = reconstruct_positions(z, fov, W / H)
    ty = math.tan(math.radians(fov) / 2)
    tx = W / H * ty
    ndc_x = p[..., 0] / (z * tx)
    ndc_y = p[..., 1] / (z * ty)
    xs = (ndc_x + 1) / 2 * W - 0.5
    ys = (1 - ndc_y) / 2 * H - 0.5
    np.testing.assert_allclose(xs, np.arange(W)[None, :].repeat(H, 0), atol=1e-12)
    np.testing.assert_allclose(ys, np.arange(H)[:, None].repeat(W, 1), atol=1e-12)
    assert np.all(p[..., 2] == -z)
    assert np.all(p[0, :, 1] > 0) and np.all(p[-1, :, 1] < 0)          # y-down image
    po = reconstruct_positions(z, fov, W / H, ortho_half_height=2.0)
    np.testing.assert_allclose(po[0, -1, :2], ((1 - 1 / W) * 2.0 * W / H, (1 - 1 / H) * 2.0),
                               atol=1e-12)


def test_light_intensities_normalise():
    P = LightingParams(I=2.0, Ip=3.0, normalize=True)
    I, Ip = light_intensities([[3, 0, 0], [0, 4, 0]], [0, 0, 0], P)
    np.testing.assert_allclose(I, [2 * 9 / 2, 2 * 16 / 2])
    np.testing.assert_allclose(Ip, [1.5, 1.5])
    I1, _ = light_intensities([[3, 0, 0], [0, 4, 0]], [0, 0, 0], P.replace(normalize=False))
    np.testing.assert_allclose(I1, [18, 32])


def test_srgb_curve():
    x = np.linspace(0, 1, 1001)
    np.testing.assert_allclose(srgb_decode(srgb_encode(x)), x, atol=1e-14)
    assert srgb_encode(0.0031308) == pytest.approx(0.0031308 * 12.92, abs=0)
    # the two pieces meet (continuity within the standard's rounding)
    assert abs(12.92 * 0.0031308 - (1.055 * 0.0031308 ** (1 / 2.4) - 0.055)) < 1e-7
    assert srgb_encode(0.5) == pytest.approx(0.7353569830524495, abs=1e-15)
    assert srgb_decode(0.5) == pytest.approx(0.21404114048223255, abs=1e-15)
    assert np.all(np.diff(srgb_encode(x)) > 0)
    assert LUMA == (0.299, 0.587, 0.114) and abs(sum(LUMA) - 1) < 1e-15


def test_display_image_clamps_and_fills_background():
    lit = np.array([[[2.0, -1.0, 0.5], [0.2, 0.2, 0.2]]])
    cov = np.array([[True, False]])
    C = display_image(lit, cov, (0.1, 0.2, 0.3))
    # the 8-bit display image: codes of the encoded, clamped radiance / of the background
    np.testing.assert_allclose(C[0, 0], [1.0, 0.0, np.floor(255 * srgb_encode(0.5) + 0.5) / 255],
                               atol=1e-15)
    np.testing.assert_allclose(C[0, 1], np.floor(255 * np.array([0.1, 0.2, 0.3]) + 0.5) / 255,
                               atol=1e-15)
    assert np.array_equal(C * 255, np.rint(C * 255))


# --- docs/toon.md: toon bands (T1) and the rim light (T2) ---

from pixelview.errors import ParamError
from pixelview.params import toon_thresholds
from pixelview.reference.lighting import rim_term, toon_band


def test_toon_band_levels_and_even_edges():
    P = LightingParams(toon_bands=3)
    assert toon_thresholds(P) == (1 / 3, 2 / 3)
    c = np.array([0.0, 0.2, 1 / 3, 0.5, 0.7, 1.0])
    np.testing.assert_array_equal(toon_band(c, P), [0.0, 0.0, 0.5, 0.5, 1.0, 1.0])
    # off: the cosine itself
    np.testing.assert_array_equal(toon_band(c, LightingParams()), c)


def test_toon_softness_is_a_smoothstep_centred_on_the_edge():
    P = LightingParams(toon_bands=2, toon_thresholds="0.4", toon_softness=0.2)
    c = np.array([0.29, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6])
    t = np.clip((c - 0.3) / 0.2, 0, 1)
    np.testing.assert_allclose(toon_band(c, P), t * t * (3 - 2 * t), atol=1e-15)
    assert toon_band(np.array([0.4]), P)[0] == 0.5


def test_a_vanishing_softness_is_a_hard_step_without_warnings():
    """s below TOON_SOFT_MIN is a step (docs/toon.md): t - s/2 == t + s/2 would divide by 0."""
    c = np.array([0.0, 0.39, 0.4, 0.41, 1.0])
    hard = toon_band(c, LightingParams(toon_bands=2, toon_thresholds="0.4"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for s in (1e-300, 1e-9, 9.9e-5):
            P = LightingParams(toon_bands=2, toon_thresholds="0.4", toon_softness=s)
            np.testing.assert_array_equal(toon_band(c, P), hard)
    np.testing.assert_array_equal(hard, [0.0, 0.0, 1.0, 1.0, 1.0])


def test_toon_bands_in_shade_quantise_each_lights_cosine():
    P = LightingParams(N=1.0, Ks=0.0, ambient=0.0, toon_bands=2, toon_thresholds="0.5")
    kd = np.ones(3)
    # cos 45 = 0.707 >= 0.5: the full band, I / r^2 = 1 / 2
    np.testing.assert_allclose(one(kd, (0, 0, 1), (0, 0, -2), (1, 0, -1), params=P), 0.5,
                               atol=1e-14)
    # cos 70 = 0.34 < 0.5: the dark band
    a = math.radians(70)
    q = (math.sin(a), 0, -2 + math.cos(a))
    assert np.all(one(kd, (0, 0, 1), (0, 0, -2), q, params=P) == 0)


def test_rim_is_fresnel_style_and_off_by_default():
    P = LightingParams(N=0.0, Ks=0.0, ambient=0.0, rim=2.0, rim_power=2.0,
                       rim_color=(1.0, 0.0, 0.5))
    col = 2.0 * srgb_decode(np.array([1.0, 0.0, 0.5]))
    n60 = (math.sin(math.radians(60)), 0, math.cos(math.radians(60)))   # n.v = 0.5
    np.testing.assert_allclose(one(np.ones(3), n60, (0, 0, -2), (0, 0, 0), params=P, ortho=True),
                               col * 0.25, atol=1e-14)
    # facing the eye: no rim; silhouette (n.v <= 0): the full rim
    assert np.all(one(np.ones(3), (0, 0, 1), (0, 0, -2), (0, 0, 0), params=P, ortho=True) == 0)
    np.testing.assert_allclose(rim_term(np.array([[1.0, 0, 0]]), np.array([[0, 0, 1.0]]), P),
                               col[None], atol=1e-15)
    assert LightingParams().rim == 0.0 and LightingParams().toon_bands == 0


@pytest.mark.parametrize("kw, words", [
    ({"toon_bands": 1}, "0 (off) or 2"),
    ({"toon_bands": 3, "toon_thresholds": "0.5"}, "needs 2 values"),
    ({"toon_bands": 3, "toon_thresholds": "0.6,0.5"}, "ascend"),
    ({"toon_bands": 2, "toon_thresholds": "1.5"}, "ascend"),
    ({"toon_bands": 2, "toon_thresholds": "nan"}, "ascend"),
    ({"toon_bands": 2, "toon_thresholds": "half"}, "numbers"),
    ({"rim_color": (2.0, 0.0, 0.0)}, "rim_color"),
    ({"rim_power": 0.5}, "rim_power"),
])
def test_toon_parameters_are_checked(kw, words):
    with pytest.raises(ParamError, match=re.escape(words)):
        LightingParams(**kw)
