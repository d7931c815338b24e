"""Keyframes (glTF 2.0, 3.11): TRS matrices and the value of animation channels at a time, with
LINEAR (rotation: slerp), STEP and CUBICSPLINE interpolation (docs/animation.md)."""

from __future__ import annotations

import numpy as np

from .model import AnimationChannel


def trs_matrix(t, r, s) -> np.ndarray:
    """4 x 4 float64 from translation, rotation quaternion (x, y, z, w; normalised here) and
    scale: ``T R S``."""
    return trs_matrices(np.asarray(t, np.float64).reshape(1, 3),
                        np.asarray(r, np.float64).reshape(1, 4),
                        np.asarray(s, np.float64).reshape(1, 3))[0]


def trs_matrices(t: np.ndarray, q: np.ndarray, s: np.ndarray) -> np.ndarray:
    """N x 4 x 4 ``T R S`` matrices from N x 3 translations, N x 4 quaternions (x, y, z, w;
    normalised here) and N x 3 scales, at once."""
    q = q / np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-300)
    x, y, z, w = q.T
    r = np.empty((len(q), 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - z * w)
    r[:, 0, 2] = 2 * (x * z + y * w)
    r[:, 1, 0] = 2 * (x * y + z * w)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - x * w)
    r[:, 2, 0] = 2 * (x * z - y * w)
    r[:, 2, 1] = 2 * (y * z + x * w)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    m = np.zeros((len(q), 4, 4))
    m[:, :3, :3] = r * s[:, None, :]
    m[:, :3, 3] = t
    m[:, 3, 3] = 1.0
    return m


def _slerp_rows(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    """Row-wise slerp of C x 4 unit quaternions, the shorter way round; lerp (renormalised)
    where the keys are (nearly) equal: ``dot > 1 - 1e-10`` (the common 0.9995 threshold is off
    by up to 4e-5 of the radius on SimpleSkin)."""
    d = np.einsum("ij,ij->i", a, b)
    b = np.where(d[:, None] < 0, -b, b)
    d = np.abs(d)
    near = d > 1.0 - 1e-10
    th = np.arccos(np.minimum(d, 1.0))
    st = np.where(near, 1.0, np.sin(th))
    wa = np.where(near, 1.0 - u, np.sin((1.0 - u) * th) / st)
    wb = np.where(near, u, np.sin(u * th) / st)
    return wa[:, None] * a + wb[:, None] * b


def sample_values(times: np.ndarray, values: np.ndarray, interpolation: str, path: str,
                  t: float) -> np.ndarray:
    """C channels with the same key ``times`` at once: ``values`` C x n x k (C x n x 3 x k for
    CUBICSPLINE: in-tangent, value, out-tangent); returns C x k at time ``t`` (clamped to the
    first and last key)."""
    cubic = interpolation == "CUBICSPLINE"
    key = (lambda i: values[:, i, 1]) if cubic else (lambda i: values[:, i])
    n = len(times)
    if t <= times[0] or n == 1:
        v = key(0)
    elif t >= times[-1]:
        v = key(n - 1)
    else:
        i = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = float(times[i]), float(times[i + 1])
        dt = t1 - t0
        u = (t - t0) / dt if dt > 0 else 0.0
        if interpolation == "STEP":
            v = key(i)
        elif cubic:
            p0, m0 = values[:, i, 1], dt * values[:, i, 2]          # value, out-tangent of i
            p1, m1 = values[:, i + 1, 1], dt * values[:, i + 1, 0]  # value, in-tangent of i+1
            u2, u3 = u * u, u * u * u
            v = ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0
                 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1)
        elif path == "rotation":
            v = _slerp_rows(key(i), key(i + 1), u)
        else:
            v = (1 - u) * key(i) + u * key(i + 1)
    v = np.asarray(v, np.float64)
    if path == "rotation":
        v = v / np.maximum(np.linalg.norm(v, axis=1, keepdims=True), 1e-300)
    return v


def sample(ch: AnimationChannel, t: float) -> np.ndarray:
    """The channel's value at time ``t`` (clamped to its first and last key)."""
    return sample_values(ch.times, ch.values[None], ch.interpolation, ch.path, t)[0]
