"""Sub-pixel accuracy of eq. (8) on exact anti-aliased straight edges (``docs/subpixel.md``),
and the synthetic edge generator that the GPU tests reuse."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pixelview.bench import subpixel_study as S
from pixelview.reference.synthetic import (edge_line, halfplane_coverage, straight_edge,
                                           supersampled_coverage)


@pytest.mark.parametrize("angle", [0.0, 90.0, 22.5, 45.0, 180 / math.pi, 77.7, 135.0, -30.0])
def test_halfplane_coverage_is_the_pixel_area(angle):
    W, H = 12, 10
    line = edge_line(W, H, angle, 0.237)
    exact = halfplane_coverage(W, H, line)
    n = 64
    ss = supersampled_coverage(W, H, lambda x, y: line.signed_distance(x, y) > 0, n)
    assert np.max(np.abs(exact - ss)) <= 1.0 / n + 1e-12
    assert abs(np.mean(exact - ss)) < 0.1 / n
    assert exact.min() == 0.0 and exact.max() == 1.0


def test_coverage_is_continuous_at_the_axis_special_case():
    a = halfplane_coverage(9, 9, edge_line(9, 9, 0.0, 0.3))
    b = halfplane_coverage(9, 9, edge_line(9, 9, 1e-4, 0.3))
    assert np.max(np.abs(a - b)) < 1e-5


def test_straight_edge_levels_and_line():
    img, line = straight_edge(20, 20, 30.0, 0.1, lo=50.0, hi=200.0)
    assert img.min() == 50.0 and img.max() == 200.0
    d = line.signed_distance(*np.meshgrid(np.arange(20), np.arange(20)))
    assert np.all(img[d > 1.0] == 200.0) and np.all(img[d < -1.0] == 50.0)


@pytest.fixture(scope="module")
def rows():
    return S.study(n_offsets=16, size=40, seed=7, rules=("spec", "spec8", "axis3"))


def test_study_covers_the_required_angles(rows):
    angles = [r["angle"] for r in rows]
    assert len(angles) >= 8 and min(angles) == 0.0 and max(angles) == 90.0
    assert 22.5 in angles and 45.0 in angles
    assert any(abs(a * 8 - round(a * 8)) > 1e-3 for a in angles)    # irrational ones
    assert all(r["n"] > 200 for r in rows)


def test_spec_rule_accuracy_over_the_angles(rows):
    """The issue's targets: mean |error| over the angles <= 0.05 px, |bias| <= 0.01 px; the
    peak-centred rule does better at every single angle."""
    assert np.mean([r["spec_mae"] for r in rows]) <= 0.05
    assert max(abs(r["spec_bias"]) for r in rows) <= 0.01
    assert np.mean([r["spec8_mae"] for r in rows]) <= 0.05
    assert max(abs(r["spec8_bias"]) for r in rows) <= 0.01
    for r in rows:
        assert r["spec_mae"] <= 0.025, r
        assert r["spec_max"] <= 0.05, r


def test_axis3_rule_limit_in_the_diagonal_sector(rows):
    """Why stage 7 centres the parabola on the peak: inside OpenCV's diagonal NMS sector
    (22.5..67.5 deg) NMS keeps pixels that are not the maximum along the dominant axis, and the
    3-sample fit around them, clamped at 0.5, misplaces them."""
    diag = [r for r in rows if 25 < r["angle"] < 65]
    assert diag and max(r["axis3_mae"] for r in diag) > 0.05
    assert all(r["spec_mae"] < r["axis3_mae"] for r in diag)
