"""Test images with exactly known edges, shared by the reference and the GPU tests.

``halfplane_coverage`` is the exact box-filtered (area) coverage of a half-plane per pixel,
``straight_edge`` turns it into a two-level anti-aliased edge image with its true line, and
``disk_coverage`` supersamples a disk. Pixel ``(x, y)`` covers ``[x - 0.5, x + 0.5) x
[y - 0.5, y + 0.5)`` (y-down, ``docs/algorithm.md`` Conventions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Line:
    """The line ``nx x + ny y = c`` (unit normal ``(nx, ny)``, pointing into the bright side)."""

    nx: float
    ny: float
    c: float

    def signed_distance(self, x, y) -> np.ndarray:
        """Signed perpendicular distance of points to the line (> 0 on the bright side)."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        return self.nx * x + self.ny * y - self.c


def edge_line(W: int, H: int, angle_deg: float, offset: float = 0.0) -> Line:
    """The line through the image centre ``((W-1)/2, (H-1)/2)`` shifted by ``offset`` pixels along
    its normal; ``angle_deg`` is the direction of the normal (0 = vertical edge, brightness
    growing with x; 90 = horizontal edge, brightness growing downwards)."""
    a = math.radians(angle_deg)
    nx, ny = math.cos(a), math.sin(a)
    cx, cy = (W - 1) / 2.0, (H - 1) / 2.0
    return Line(nx, ny, nx * cx + ny * cy + offset)


def _ramp2(s: np.ndarray) -> np.ndarray:
    return 0.5 * np.maximum(s, 0.0) ** 2


def halfplane_coverage(W: int, H: int, line: Line) -> np.ndarray:
    """Exact fraction of each pixel square lying on the bright side ``n.p > c`` of ``line``.

    For ``u`` uniform on the unit square, ``n.u`` is the sum of two uniform variables of widths
    ``|nx|`` and ``|ny|``; the covered area is its CDF at the pixel's signed distance ``d``
    (a piecewise quadratic, written with ramps). Exact up to rounding."""
    x = np.arange(W, dtype=np.float64)[None, :]
    y = np.arange(H, dtype=np.float64)[:, None]
    d = line.signed_distance(x, y)          # > 0: pixel centre on the bright side
    a, b = abs(line.nx), abs(line.ny)
    if min(a, b) < 1e-7:                    # axis-aligned: a box of width 1
        return np.clip(d + 0.5, 0.0, 1.0) * np.ones((H, W))
    s, t = (a + b) / 2.0, abs(a - b) / 2.0
    cov = (_ramp2(d + s) - _ramp2(d + t) - _ramp2(d - t) + _ramp2(d - s)) / (a * b)
    cov = np.where(d >= s, 1.0, np.where(d <= -s, 0.0, cov))   # exact outside the ramp
    return np.clip(cov, 0.0, 1.0)


def supersampled_coverage(W: int, H: int, inside, n: int = 64) -> np.ndarray:
    """Fraction of ``n x n`` sample points per pixel (at ``x - 0.5 + (i + 0.5)/n``) for which
    ``inside(x, y)`` (a vectorised predicate on float arrays) is true."""
    o = (np.arange(n, dtype=np.float64) + 0.5) / n - 0.5
    out = np.zeros((H, W), dtype=np.float64)
    ys, xs = np.mgrid[0:H, 0:W].astype(np.float64)
    for oy in o:
        for ox in o:
            out += inside(xs + ox, ys + oy)
    return out / (n * n)


def straight_edge(W: int, H: int, angle_deg: float, offset: float = 0.0, lo: float = 50.0,
                  hi: float = 200.0) -> tuple[np.ndarray, Line]:
    """A noise-free anti-aliased straight edge: ``lo + (hi - lo) * coverage`` (grey, 0..255
    units), and its true line."""
    line = edge_line(W, H, angle_deg, offset)
    return lo + (hi - lo) * halfplane_coverage(W, H, line), line


def disk_coverage(W: int, H: int, cx: float, cy: float, R: float, n: int = 8) -> np.ndarray:
    """Supersampled (``n x n``) coverage of the disk of radius ``R`` centred at ``(cx, cy)``."""
    return supersampled_coverage(W, H, lambda x, y: (x - cx) ** 2 + (y - cy) ** 2 < R * R, n)
