"""Stages 2-7b of ``docs/algorithm.md`` in float64: greyscale, Gaussian blur (eq. 6, 7), Sobel
(eq. 4) and magnitude (eq. 5), OpenCV's non-maximum suppression and double threshold, exact
hysteresis, eq. (8) sub-pixel refinement and geometry edges.

Images are y-down H x W arrays; ``gx > 0`` where the image gets brighter to the right, ``gy > 0``
where it gets brighter downwards.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from ..params import EdgeParams

#: round(tan(22.5 deg) * 2^15), OpenCV's NMS sector constant
TG22 = 13573

_EIGHT = np.ones((3, 3), dtype=bool)


def grayscale(C) -> np.ndarray:
    """Stage 2: ``gray = 255 (R + G + B) / 3`` of an H x W x 3 sRGB 0..1 image (the paper's mean
    of R, G, B, on OpenCV's 0..255 scale)."""
    C = np.asarray(C, dtype=np.float64)
    return 255.0 * (C[..., 0] + C[..., 1] + C[..., 2]) / 3.0


def gaussian_kernel(size: int, sigma: float) -> np.ndarray:
    """eq. (7) ``G(x, y) = exp(-(x^2 + y^2) / (2 sigma^2))`` sampled at the integer offsets of a
    ``size x size`` window and normalised to sum 1 (the 1/(2 pi sigma^2) factor cancels).
    ``size = 3``, ``sigma = 1`` is eq. (6)."""
    if size < 1 or size % 2 != 1:
        raise ValueError(f"Gaussian size must be odd and >= 1, not {size}")
    r = size // 2
    o = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-(o[:, None] ** 2 + o[None, :] ** 2) / (2.0 * float(sigma) ** 2))
    return g / g.sum()


def _correlate_replicate(img: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """``out(x, y) = sum_ij kernel(j, i) img(clamp(x + i), clamp(y + j))``, offsets in row-major
    order (a fixed summation order: a constant image stays exactly constant)."""
    kh, kw = kernel.shape
    ry, rx = kh // 2, kw // 2
    H, W = img.shape
    p = np.pad(img, ((ry, ry), (rx, rx)), mode="edge")
    out = np.zeros((H, W), dtype=np.float64)
    for j in range(kh):
        for i in range(kw):
            w = kernel[j, i]
            if w != 0.0:
                out += w * p[j:j + H, i:i + W]
    return out


def round_to_8bit(x) -> np.ndarray:
    """``floor(x + 0.5)`` clamped to 0..255 (nearest integer, halves up): OpenCV's 8-bit input."""
    return np.clip(np.floor(np.asarray(x, dtype=np.float64) + 0.5), 0.0, 255.0)


def gaussian_blur(gray, size: int, sigma: float, round8: bool = False) -> np.ndarray:
    """Stage 3: ``gray (*) G`` with the eq. (7) kernel, replicate border; ``size = 1`` copies.
    ``round8`` rounds the result to 8-bit integers (``edge.canny_8bit``)."""
    g = np.asarray(gray, dtype=np.float64)
    out = g.copy() if size == 1 else _correlate_replicate(g, gaussian_kernel(size, sigma))
    return round_to_8bit(out) if round8 else out


KX = np.array([[-1.0, 0.0, 1.0], [-2.0, 0.0, 2.0], [-1.0, 0.0, 1.0]])
KY = KX.T.copy()


def sobel(blur) -> tuple[np.ndarray, np.ndarray]:
    """Stage 4, eq. (4): ``gx = sum K_x(i, j) blur(x + i, y + j)`` with
    ``K_x = [-1 0 1; -2 0 2; -1 0 1]`` (rows j = -1, 0, 1), ``K_y = K_x^T``; replicate border.
    Exact for integer input."""
    b = np.asarray(blur, dtype=np.float64)
    return _correlate_replicate(b, KX), _correlate_replicate(b, KY)


def magnitude(gx, gy) -> np.ndarray:
    """eq. (5): ``sqrt(gx^2 + gy^2)`` (OpenCV's ``L2gradient=True``)."""
    gx = np.asarray(gx, dtype=np.float64)
    gy = np.asarray(gy, dtype=np.float64)
    return np.sqrt(gx * gx + gy * gy)


def _opencv_sq_threshold(t: float) -> int:
    """OpenCV's L2 threshold on squared magnitudes: ``floor(min(t, 32767)^2)`` (``t > 0``)."""
    t = min(32767.0, float(t))
    if t > 0:
        t = t * t
    return math.floor(t)


def _as_int(a: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    r = np.rint(a)
    if not np.all(r == a):
        raise ValueError(f"integer NMS needs integer {name} (8-bit blurred input)")
    return r.astype(np.int64)


def _neighbours(m: np.ndarray) -> dict:
    """The 8 neighbours of every pixel, 0 outside the image (OpenCV's zero magnitude border)."""
    p = np.pad(m, 1, mode="constant", constant_values=0)
    H, W = m.shape
    return {(dx, dy): p[1 + dy:1 + dy + H, 1 + dx:1 + dx + W]
            for dy in (-1, 0, 1) for dx in (-1, 0, 1) if (dx, dy) != (0, 0)}


def nms(gx, gy, mag, low: float, high: float, integer: bool = False) -> np.ndarray:
    """Stage 5: OpenCV's non-maximum suppression and low threshold. Returns ``nms = mag`` where
    kept and above ``low``, else 0.

    Sectors from ``ax = |gx|``, ``ay = |gy|``: horizontal if ``ay 32768 < ax 13573``, vertical if
    ``ay 32768 > ax (13573 + 65536)``, else diagonal. Horizontal keeps ``m > m(x-1) and
    m >= m(x+1)``; vertical ``m > m(y-1) and m >= m(y+1)``; diagonal, ``s = -1`` if
    ``gx gy < 0`` else +1, ``m > m(x-s, y-1) and m > m(x+s, y+1)``. Outside neighbours are 0.
    ``low``/``high`` are swapped if ``low > high`` (only the lower one is used here).

    ``integer=True`` (8-bit input, integer ``gx``, ``gy``) compares OpenCV's integers: ``m2 =
    gx^2 + gy^2`` against ``floor(min(low, 32767)^2)`` and between neighbours.
    """
    low = min(low, high)
    if integer:
        ix, iy = _as_int(gx, "gx"), _as_int(gy, "gy")
        ax, ay = np.abs(ix), np.abs(iy)
        m = ix * ix + iy * iy
        above = m > _opencv_sq_threshold(low)
        sgn_neg = (ix * iy) < 0
    else:
        gxf = np.asarray(gx, dtype=np.float64)
        gyf = np.asarray(gy, dtype=np.float64)
        ax, ay = np.abs(gxf), np.abs(gyf)
        m = np.asarray(mag, dtype=np.float64)
        above = m > low
        sgn_neg = (gxf * gyf) < 0
    y15 = ay * 32768
    tg22x = ax * TG22
    horiz = y15 < tg22x
    vert = ~horiz & (y15 > ax * (TG22 + 65536))
    diag = ~horiz & ~vert
    nb = _neighbours(m)
    keep_h = (m > nb[(-1, 0)]) & (m >= nb[(1, 0)])
    keep_v = (m > nb[(0, -1)]) & (m >= nb[(0, 1)])
    keep_dp = (m > nb[(-1, -1)]) & (m > nb[(1, 1)])     # s = +1
    keep_dn = (m > nb[(1, -1)]) & (m > nb[(-1, 1)])     # s = -1
    keep_d = np.where(sgn_neg, keep_dn, keep_dp)
    keep = above & ((horiz & keep_h) | (vert & keep_v) | (diag & keep_d))
    return np.where(keep, np.asarray(mag, dtype=np.float64), 0.0)


def thresholds(values, low: float, high: float, integer: bool = False):
    """Stage 5's double threshold: ``(candidate, strong) = (v > low, v > high)`` after swapping
    ``low > high``. ``integer=True`` compares ``round(v^2)`` (v = sqrt of an integer) with
    OpenCV's ``floor(t^2)``, bit-exact with ``cv2.Canny(..., L2gradient=True)``."""
    low, high = min(low, high), max(low, high)
    v = np.asarray(values, dtype=np.float64)
    if integer:
        m2 = np.rint(v * v).astype(np.int64)
        return m2 > _opencv_sq_threshold(low), m2 > _opencv_sq_threshold(high)
    return v > low, v > high


def hysteresis(nms_or_mag, low: float, high: float, passes: int = 0,
               integer: bool = False) -> np.ndarray:
    """Stage 6: the candidate pixels (``> low``) 8-connected through candidates to a strong
    pixel (``> high``). ``passes = 0``: exact, the 8-connected components of the candidates that
    hold a strong pixel. ``passes = n > 0``: at most ``n`` 3x3 growth steps from the strong
    pixels through candidates. ``integer`` as in :func:`thresholds`."""
    cand, strong = thresholds(nms_or_mag, low, high, integer)
    if passes <= 0:
        labels, count = ndimage.label(cand, structure=_EIGHT)
        if count == 0:
            return np.zeros(cand.shape, dtype=bool)
        hit = np.zeros(count + 1, dtype=bool)
        hit[np.unique(labels[strong])] = True
        hit[0] = False
        return hit[labels]
    e = strong.copy()
    for _ in range(passes):
        grown = cand & ndimage.binary_dilation(e, structure=_EIGHT)
        if np.array_equal(grown, e):
            break
        e = grown
    return e


def subpixel(gx, gy, mag, edges) -> np.ndarray:
    """Stage 7, eq. (8) with n = 2, peak-centred along the dominant gradient axis (x if
    ``|gx| >= |gy|``, else y). With the magnitudes ``m(-2) .. m(+2)`` along that axis: if a
    neighbour is the larger one (``m(-1) > m(0)`` and ``m(-1) >= m(+1)``, or ``m(+1) > m(0)`` and
    ``m(+1) > m(-1)``), the Lagrange parabola is fitted through that neighbour and its two
    neighbours and its vertex taken relative to the pixel (so ``t`` lies in [-1.5, 1.5]);
    otherwise through ``m(-1), m(0), m(+1)``. Each vertex is
    ``t = 0.5 (a - c) / (a - 2b + c)``, ``0`` when ``a - 2b + c >= -1e-6 max(b, 1)``, clamped to
    [-0.5, 0.5] around its centre. Returns H x W x 2 ``(dx, dy)``: ``(t, 0)`` or ``(0, t)``;
    ``(0, 0)`` off edges. Replicate border."""
    gx = np.asarray(gx, dtype=np.float64)
    gy = np.asarray(gy, dtype=np.float64)
    m = np.asarray(mag, dtype=np.float64)
    H, W = m.shape
    p = np.pad(m, 2, mode="edge")
    xaxis = np.abs(gx) >= np.abs(gy)

    def at(k):
        return np.where(xaxis, p[2:H + 2, 2 + k:W + 2 + k], p[2 + k:H + 2 + k, 2:W + 2])

    a2, a, b, c, c2 = at(-2), at(-1), at(0), at(1), at(2)
    t = parabola_vertex(a, b, c)
    t = np.where((a > b) & (a >= c), parabola_vertex(a2, a, b) - 1.0, t)
    t = np.where((c > b) & (c > a), parabola_vertex(b, c, c2) + 1.0, t)
    t = np.where(np.asarray(edges, dtype=bool), t, 0.0)
    out = np.zeros((H, W, 2), dtype=np.float64)
    out[..., 0] = np.where(xaxis, t, 0.0)
    out[..., 1] = np.where(xaxis, 0.0, t)
    return out


def subpixel_axis3(gx, gy, mag, edges) -> np.ndarray:
    """The first reading of eq. (8), kept for the accuracy study: the parabola through
    ``m(-1), m(0), m(+1)`` along the dominant axis only (``t`` in [-0.5, 0.5]). Less accurate
    between 22.5 and 67.5 degrees, where OpenCV's diagonal NMS keeps pixels beside the peak
    (``docs/subpixel.md``)."""
    gx = np.asarray(gx, dtype=np.float64)
    gy = np.asarray(gy, dtype=np.float64)
    m = np.asarray(mag, dtype=np.float64)
    e = np.asarray(edges, dtype=bool)
    p = np.pad(m, 1, mode="edge")
    xaxis = np.abs(gx) >= np.abs(gy)
    a = np.where(xaxis, p[1:-1, :-2], p[:-2, 1:-1])
    c = np.where(xaxis, p[1:-1, 2:], p[2:, 1:-1])
    t = np.where(e, parabola_vertex(a, m, c), 0.0)
    out = np.zeros(m.shape + (2,), dtype=np.float64)
    out[..., 0] = np.where(xaxis, t, 0.0)
    out[..., 1] = np.where(xaxis, 0.0, t)
    return out


def parabola_vertex(a, b, c) -> np.ndarray:
    """eq. (8), n = 2: offset of the vertex of the parabola through (-1, a), (0, b), (1, c),
    with the spec's guards (no peak -> 0; clamp to [-0.5, 0.5])."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    c = np.asarray(c, dtype=np.float64)
    den = a - 2.0 * b + c
    peak = den < -1e-6 * np.maximum(b, 1.0)
    t = np.where(peak, 0.5 * (a - c) / np.where(peak, den, -1.0), 0.0)
    return np.clip(t, -0.5, 0.5)


def geometry_edges(depth, normal, ids, params: EdgeParams) -> np.ndarray:
    """Stage 7b: G-buffer discontinuities. For each pixel and its right and lower neighbour, an
    edge if the object ids differ (``params.object_ids``), or one of the two is background
    (``z = 0``) and the other not, or ``|z - z'| > depth_threshold * min(z, z')``, or (both
    covered) the angle between the normals exceeds ``normal_threshold`` degrees, i.e.
    ``n^.n'^ < cos(normal_threshold)``. The edge goes on the nearer pixel (smaller ``z``; a
    covered pixel is nearer than background; the pixel itself on a tie). Returns H x W bool."""
    z = np.asarray(depth, dtype=np.float64)
    H, W = z.shape
    cov = z > 0
    nrm = np.asarray(normal, dtype=np.float64).reshape(H, W, 3)
    ln = np.sqrt(np.sum(nrm * nrm, axis=-1, keepdims=True))
    unit = np.where(ln > 0, nrm / np.where(ln > 0, ln, 1.0), 0.0)
    has_n = ln[..., 0] > 0
    idv = None if ids is None else np.asarray(ids).reshape(H, W)
    cos_thr = math.cos(math.radians(params.normal_threshold))
    out = np.zeros((H, W), dtype=bool)
    for sl_a, sl_b in (((slice(None), slice(0, W - 1)), (slice(None), slice(1, W))),
                       ((slice(0, H - 1), slice(None)), (slice(1, H), slice(None)))):
        za, zb = z[sl_a], z[sl_b]
        ca, cb = cov[sl_a], cov[sl_b]
        both = ca & cb
        jump = ca != cb
        jump |= both & (np.abs(za - zb) > params.depth_threshold * np.minimum(za, zb))
        if params.object_ids and idv is not None:
            jump |= idv[sl_a] != idv[sl_b]
        dots = np.sum(unit[sl_a] * unit[sl_b], axis=-1)
        jump |= both & has_n[sl_a] & has_n[sl_b] & (dots < cos_thr)
        # the nearer pixel: background is infinitely far
        a_nearer = (ca & ~cb) | (both & (za <= zb)) | (~ca & ~cb)
        out[sl_a] |= jump & a_nearer
        out[sl_b] |= jump & ~a_nearer
    return out


def canny(gray, params: EdgeParams) -> dict:
    """Stages 3-7 on a 0..255 greyscale image: ``{'blur', 'gx', 'gy', 'magnitude', 'nms',
    'edges', 'subpixel'}`` (``subpixel`` is zero when ``params.subpixel`` is off). With
    ``params.canny_8bit`` the blur is rounded to 8 bits and NMS and thresholds use OpenCV's
    integer arithmetic: ``edges`` then equals ``cv2.Canny(blur, low, high, L2gradient=True)``."""
    integer = bool(params.canny_8bit)
    b = gaussian_blur(gray, params.blur_size, params.sigma, round8=integer)
    gx, gy = sobel(b)
    mag = magnitude(gx, gy)
    n = nms(gx, gy, mag, params.low, params.high, integer=integer)
    e = hysteresis(n, params.low, params.high, passes=params.hysteresis_passes,
                   integer=integer)
    if params.subpixel:
        sp = subpixel(gx, gy, mag, e)
    else:
        sp = np.zeros(e.shape + (2,), dtype=np.float64)
    return {"blur": b, "gx": gx, "gy": gy, "magnitude": mag, "nms": n, "edges": e,
            "subpixel": sp}
