"""Surface texels (``pixelate.grid`` 'surface', pixelview/chain/texels.py; docs/algorithm.md,
"Surface texels") in float64: the G-buffer's attributes at the texel centres.

A pixel's texel: its model anchor ``p`` (the surface point in the rest pose, relative to the
rest centre) on the plane of its normal's dominant axis (``(p.y, p.z)``, ``(p.x, p.z)`` or
``(p.x, p.y)`` for x, y, z; ties x, then y: the surface dither anchor's rule), cut into squares
of world size ``cell`` (``stable.texel_cell``). The attribute a pixel gets is its triangle's
attribute (affine over the triangle, extended beyond it) at the point of the triangle's plane
that projects to its texel's centre; the GPU finds that point from the screen derivatives
(``gbuffer.frag``, ``TEXEL_SNAP``), this reference from the triangle's vertices.
"""

from __future__ import annotations

import numpy as np


def dominant_axis(n: np.ndarray) -> np.ndarray:
    """0, 1, 2 for a dominant |x|, |y|, |z| of ``n`` (... x 3); ties x, then y."""
    a = np.abs(np.asarray(n, np.float64))
    return np.where((a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2]), 0,
                    np.where(a[..., 1] >= a[..., 2], 1, 2))


_PLANE = np.array([[1, 2], [0, 2], [0, 1]])


def plane_coords(p: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The two coordinates of ``p`` (... x 3) on the plane of ``axis`` (...)."""
    idx = _PLANE[np.asarray(axis)]
    return np.take_along_axis(np.asarray(p, np.float64), idx, axis=-1)


def texel_index(p: np.ndarray, axis: np.ndarray, cell: float) -> np.ndarray:
    """The integer texel (... x 2) of surface points ``p`` with dominant ``axis``."""
    return np.floor(plane_coords(p, axis) / cell).astype(np.int64)


def texel_centre(p: np.ndarray, axis: np.ndarray, cell: float) -> np.ndarray:
    """The plane coordinates (... x 2) of the centre of the texel of ``p``."""
    return (texel_index(p, axis, cell) + 0.5) * cell


def snapped_attributes(tri_p: np.ndarray, tri_a: np.ndarray, p: np.ndarray, axis: np.ndarray,
                       cell: float) -> np.ndarray:
    """The attributes (n x k) at the texel centres: pixel ``i`` lies on the triangle with
    anchor vertices ``tri_p[i]`` (3 x 3) and attributes ``tri_a[i]`` (3 x k), at anchor point
    ``p[i]`` with dominant ``axis[i]``. The point of the triangle's plane whose plane
    coordinates are the centre has barycentric coordinates ``(1 - u - v, u, v)`` with
    ``[e1 e2] (u, v) = c - v0`` on the plane (``e1 = v1 - v0``, ``e2 = v2 - v0``)."""
    c = texel_centre(p, axis, cell)
    ax = np.asarray(axis)
    v = [plane_coords(tri_p[:, k], ax) for k in range(3)]
    e1, e2, r = v[1] - v[0], v[2] - v[0], c - v[0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (r[:, 0] * e2[:, 1] - r[:, 1] * e2[:, 0]) / det
        w = (e1[:, 0] * r[:, 1] - e1[:, 1] * r[:, 0]) / det
    lam = np.stack([1.0 - u - w, u, w], axis=-1)
    return np.einsum("nk,nkc->nc", lam, np.asarray(tri_a, np.float64))
