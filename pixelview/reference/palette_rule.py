"""Stage 9, palette rule ``pair`` (``docs/algorithm.md``), in float64; and OKLab.

The original rule ('segment') starts from the nearest palette colour and adds the partner whose
segment passes nearest to ``lin(C)``: on PICO-8 a mid grey becomes lavender dithered with dark
green. 'pair' scores every single colour and every pair among the ``K = 8`` palette colours
nearest to ``C`` by what the eye sees: the OKLab distance of the dithered mix (the linear-light
mix of ``k / 64`` of the second colour, ``k`` from the eq. (9)-weighted projection as before) to
``C``, plus ``t (1 - t) (0.05 dL^2 + hue_penalty dab^2)``, the variance of the cell's pixels in
OKLab with chroma weighted up: pairs that mix hues cost more than pairs along one ramp.
"""

from __future__ import annotations

import numpy as np

from .color import LUMA

K = 8
L_PENALTY = 0.05
_W = np.asarray(LUMA, dtype=np.float64)

#: OKLab (Ottosson 2020): linear sRGB -> LMS, and cube-rooted LMS -> Lab
M1 = np.array([[0.4122214708, 0.5363325363, 0.0514459929],
               [0.2119034982, 0.6806995451, 0.1073969566],
               [0.0883024619, 0.2817188376, 0.6299787005]])
M2 = np.array([[0.2104542553, 0.7936177850, -0.0040720468],
               [1.9779984951, -2.4285922050, 0.4505937099],
               [0.0259040371, 0.7827717662, -0.8086757660]])


def oklab(lin) -> np.ndarray:
    """OKLab of linear sRGB colours (... x 3)."""
    lin = np.asarray(lin, dtype=np.float64)
    return np.cbrt(np.maximum(lin @ M1.T, 0.0)) @ M2.T


def pair_pick(codes: np.ndarray, c_lin: np.ndarray, pal: np.ndarray, pal_lin: np.ndarray,
              hue_penalty: float):
    """For M colours (``codes`` M x 3 int, ``c_lin`` their linear values): ``(p1, p2, k)`` with
    the dither output ``p2`` where ``Mr[R] <= k``, else ``p1``.

    A code equal to a palette colour's code gives that colour (the first such index). Candidates:
    the ``K`` palette colours smallest in ``dL^2 + (1 + hue_penalty) dab^2`` (OKLab, stable by
    index). Costs: a single colour ``|ok(C) - ok(p)|^2``; a pair ``(a, b)`` (a before b in the
    candidate order) ``|ok(C) - ok(mix)|^2 + t (1 - t) (0.05 dL^2 + hue_penalty dab^2)`` with
    ``t = k / 64``, ``k = floor(64 f + 0.5)``, ``f`` the clamped eq. (9)-weighted projection of
    ``lin(C)`` on ``[lin(a), lin(b)]``, ``mix = lin(a) + t (lin(b) - lin(a))``. The lowest cost
    wins; ties go to the earlier: singles before pairs, then candidate order."""
    n = len(pal)
    M = len(codes)
    kk = min(K, n)
    okc = oklab(c_lin)
    okp = oklab(pal_lin)
    pcodes = np.floor(np.asarray(pal, np.float64) * 255.0 + 0.5).astype(np.int64)
    d = okc[:, None, :] - okp[None, :, :]
    sel = d[..., 0] ** 2 + (1.0 + hue_penalty) * (d[..., 1] ** 2 + d[..., 2] ** 2)
    cand = np.argsort(sel, axis=1, kind="stable")[:, :kk]
    rows = np.arange(M)
    best = np.full(M, np.inf)
    p1 = cand[:, 0].copy()
    p2 = p1.copy()
    k = np.zeros(M, dtype=np.int64)
    for a in range(kk):
        i = cand[:, a]
        c = np.sum(d[rows, i] ** 2, axis=-1)
        better = c < best
        best[better], p1[better], p2[better], k[better] = c[better], i[better], i[better], 0
    for a in range(kk - 1):
        for b in range(a + 1, kk):
            i, j = cand[:, a], cand[:, b]
            la = pal_lin[i]
            v = pal_lin[j] - la
            vv = np.sum(_W * v * v, axis=-1)
            ok = vv > 0
            f = np.clip(np.sum(_W * (c_lin - la) * v, axis=-1) / np.where(ok, vv, 1.0), 0.0, 1.0)
            kq = np.floor(64.0 * f + 0.5)
            t = kq / 64.0
            e = okc - oklab(la + t[:, None] * v)
            dd = okp[j] - okp[i]
            c = np.sum(e * e, axis=-1) + t * (1.0 - t) * (
                L_PENALTY * dd[:, 0] ** 2 + hue_penalty * (dd[:, 1] ** 2 + dd[:, 2] ** 2))
            c = np.where(ok, c, np.inf)
            better = c < best
            best[better], p1[better], p2[better] = c[better], i[better], j[better]
            k[better] = kq[better].astype(np.int64)
    # palette colours pass through unchanged
    eq = np.all(codes[:, None, :] == pcodes[None, :, :], axis=-1)
    has = eq.any(axis=1)
    first = np.argmax(eq, axis=1)
    p1 = np.where(has, first, p1)
    p2 = np.where(has, first, p2)
    k = np.where(has, 0, k)
    return p1, p2, k
