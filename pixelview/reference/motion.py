"""Float64 reference of the motion vectors (docs/algorithm.md, "Motion vectors"): a pixel's
surface point, reconstructed from the G-buffer's depth as the lighting does (stage 0), moved by
the inverse of its item's motion (``motion``: 4 x 4 world matrix, previous world = motion @
current world; identity for a still point) and projected with the previous camera: its previous
position in full-frame pixels (x right, y down, pixel centres at + 0.5) and view depth.
Independent of the shader: only the camera matrices are shared."""

from __future__ import annotations

import numpy as np


def world_positions(depth, camera) -> np.ndarray:
    """H x W x 3 world positions of a full-resolution depth (linear view depth, 0 = none)."""
    z = np.asarray(depth, np.float64)
    H, W = z.shape
    x = (np.arange(W) + 0.5 + camera.pixel_offset[0]) / W * 2.0 - 1.0
    y = 1.0 - (np.arange(H) + 0.5 + camera.pixel_offset[1]) / H * 2.0
    if camera.ortho:
        hx, hy = camera.half_width, camera.half_height
        X = np.broadcast_to(x[None, :] * hx, z.shape)
        Y = np.broadcast_to(y[:, None] * hy, z.shape)
    else:
        t = np.tan(np.radians(camera.fovy) / 2.0)
        X, Y = x[None, :] * t * camera.aspect * z, y[:, None] * t * z
    pv = np.stack([X, Y, -z], axis=-1)
    inv = np.linalg.inv(camera.view)
    return pv @ inv[:3, :3].T + inv[:3, 3]


def previous_positions(depth, camera, prev_camera, motion=None) -> np.ndarray:
    """H x W x 3: previous pixel x, y and view depth of every pixel of ``depth`` (``camera``
    drew it), the points moved back by ``motion`` (4 x 4 or None) and seen by ``prev_camera``."""
    p = world_positions(depth, camera)
    if motion is not None:
        m = np.asarray(motion, np.float64)
        p = p @ m[:3, :3].T + m[:3, 3]
    v = p @ prev_camera.view[:3, :3].T + prev_camera.view[:3, 3]
    clip = np.concatenate([v, np.ones(v.shape[:-1] + (1,))], axis=-1) @ prev_camera.proj.T
    H, W = p.shape[:2]
    w = clip[..., 3]
    ndc = clip[..., :2] / np.where(np.abs(w) > 1e-300, w, 1.0)[..., None]
    return np.stack([(ndc[..., 0] + 1.0) * 0.5 * W, (1.0 - ndc[..., 1]) * 0.5 * H, -v[..., 2]],
                    axis=-1)
