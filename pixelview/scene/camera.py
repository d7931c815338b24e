"""Orbit camera fitted to the scene bounds, all in float64.

Matrices use column vectors (``clip = proj @ view @ [p, 1]``). The view matrix is composed with
each item's world transform in float64 and only the product is cast to float32 (camera-relative
rendering), so a scene far from the origin loses no precision. Near and far are fitted to the
scene's bounding sphere as seen from the eye, which keeps the far/near ratio small at every scale
from 1e-6 to 1e7 units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..color import blocks_along
from ..params import CameraParams


def _unit(v: np.ndarray, fallback) -> np.ndarray:
    """``v`` normalised; ``fallback`` where it has no direction (zero, tiny or non-finite):
    no numpy warning, no NaN (issue 23: a collapsed pose put the eye on the target)."""
    n = float(np.linalg.norm(v)) if np.isfinite(v).all() else 0.0
    if not (n > 1e-300 and math.isfinite(n)):
        return np.asarray(fallback, np.float64)
    return v / n


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """World -> view matrix of an eye looking at ``target``; an eye on the target (or a
    non-finite one) looks down -z, an ``up`` along the view direction is replaced by +z."""
    f = _unit(np.asarray(target, np.float64) - eye, (0.0, 0.0, -1.0))
    s = np.cross(f, up)
    if not np.linalg.norm(s) >= 1e-12:  # looking straight along up (or no up)
        s = np.cross(f, np.array([0.0, 0.0, 1.0]))
    s = _unit(s, (1.0, 0.0, 0.0))
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fovy_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    t = 1.0 / math.tan(math.radians(fovy_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = t / aspect
    m[1, 1] = t
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def orthographic(half_w: float, half_h: float, near: float, far: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 0] = 1.0 / half_w
    m[1, 1] = 1.0 / half_h
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


@dataclass(frozen=True)
class Camera:
    """A resolved camera for one frame: matrices and the numbers the shaders need."""

    view: np.ndarray          # 4x4 float64, world -> view
    proj: np.ndarray          # 4x4 float64, view -> clip (OpenGL convention, y up)
    eye: np.ndarray           # world position of the eye
    target: np.ndarray
    near: float
    far: float
    ortho: bool
    fovy: float               # degrees (perspective)
    half_height: float        # view-space half height at distance 1 (persp) or absolute (ortho)
    aspect: float             # W / H
    scene_center: np.ndarray
    scene_radius: float
    right: np.ndarray | None = None     # world axes of the view (x right, y up)
    up: np.ndarray | None = None
    block_world: float = 0.0  # world size of one block at the target plane (0: not computed)
    lattice: tuple = (0, 0)   # snapped pan: integer block lattice coordinates (x right, y up)
    remainder: tuple = (0.0, 0.0)  # pan - snapped pan, in blocks (x right, y up)
    snapped: bool = False
    # the lens shift of a snapped pan, in whole pixels (x right, y down): pixel (x, y) of this
    # frame shows what pixel (x, y) + pixel_offset of the unshifted frustum would show
    pixel_offset: tuple = (0, 0)

    def display_shift(self, block: int) -> tuple[float, float]:
        """The shift (x right, y down, in render pixels) that puts the snapped image where the
        unsnapped camera would have drawn it: the viewer applies it when showing the frame."""
        return (-self.remainder[0] * block, self.remainder[1] * block)

    @property
    def half_width(self) -> float:
        return self.half_height * self.aspect

    def to_view(self, p: np.ndarray) -> np.ndarray:
        """World points (n x 3) -> view space (n x 3), float64."""
        p = np.atleast_2d(np.asarray(p, dtype=np.float64))
        return p @ self.view[:3, :3].T + self.view[:3, 3]

    def model_view(self, transform: np.ndarray) -> np.ndarray:
        return self.view @ transform

    def raster_proj(self, width: int, height: int, block: int = 1) -> np.ndarray:
        """The projection for rasterising into a chain texture (row 0 = image top).

        Flips y (so texture row 0 is the top of the image). ``proj`` already holds a snapped
        camera's lens shift. With ``block = P > 1`` it maps the
        full ``width x height`` frame onto a ``ceil(W/P) x ceil(H/P)`` target so that block
        ``(bx, by)`` samples exactly the full-resolution pixel ``(bx P + P//2, by P + P//2)``
        (the centre sample of ``docs/algorithm.md``, stage 8).
        """
        flip = np.diag([1.0, -1.0, 1.0, 1.0])
        m = flip @ self.proj
        if block > 1:
            s = np.eye(4)
            for axis, n in ((0, width), (1, height)):
                nb = blocks_along(n, block)
                a = n / (block * nb)
                shift = block // 2 + 0.5 - block / 2.0   # full-res pixels
                s[axis, axis] = a
                s[axis, 3] = a - 1.0 - 2.0 * shift / (block * nb)
            m = s @ m
        return m


def _box_fit(corners: np.ndarray, target: np.ndarray, right, up, back, tx: float, ty: float,
             margin: float = 1.06) -> float:
    """The smallest distance along ``back`` from ``target`` at which every corner lies inside a
    frustum of half-angle tangents (tx, ty); ``margin`` leaves a little air around the scene."""
    rel = corners - target
    x, y, z = rel @ right, rel @ up, rel @ back
    return float(np.max(z + margin * np.maximum(np.abs(x) / tx, np.abs(y) / ty)))


def _near_far(eye, back, center, radius, corners) -> tuple[float, float]:
    """Near and far planes hugging the scene: the view depths of the bounding box's corners
    (the nearest point of a box to a plane is a corner), padded by 2 % of the scene radius; the
    bounding sphere where there is no box. A camera inside the scene gets near = far * 1e-4."""
    if corners is not None:
        depths = (eye - corners) @ back
        lo, hi = float(depths.min()), float(depths.max())
    else:
        d = float(np.dot(eye - center, back))
        lo, hi = d - radius, d + radius
    pad = 0.02 * radius
    far = hi + pad
    near = max(lo - pad, far * 1e-4)
    return near, far


def fit_camera(params: CameraParams, center: np.ndarray, radius: float,
               size: tuple[int, int], bounds: np.ndarray | None = None, block: int = 1,
               sphere: bool = False) -> Camera:
    """The orbit camera of ``params`` around a scene with bounding sphere (center, radius).

    With ``bounds`` (the 2 x 3 world AABB) the fitted distance frames the box's corners for this
    view direction (tight for flat or long scenes); without, or with ``sphere``, it frames the
    sphere (the same scale from every direction). Near and far come from the box where there
    is one.

    ``params.snap`` (docs/algorithm.md, "Pixel-stable camera"): the scene is framed by its
    sphere, the eye orbits the scene centre, and the pan becomes a lens shift by a whole number
    of blocks: the pan in blocks of ``block`` pixels (``s`` = a block's world size at the
    target plane) rounded to integers ``(i, j)`` (``Camera.lattice``), the projection shifted by
    ``(i P, -j P)`` pixels (``Camera.pixel_offset``). The image then moves by whole blocks and
    nothing else changes, in both projections (no parallax: the eye does not move);
    ``Camera.remainder`` keeps the sub-block rest for the display.

    ``params.yaw_step`` / ``pitch_step`` (stepped rotation): the view is drawn at
    ``params.view_yaw`` / ``view_pitch``, the angles on their steps, so every angle between two
    steps gives the same camera, bit for bit."""
    w, h = size
    sphere = sphere or params.snap
    fit_bounds = None if sphere else bounds
    aspect = w / h
    center = np.asarray(center, dtype=np.float64)
    center = np.where(np.isfinite(center), center, 0.0)
    radius = float(radius)
    if not (math.isfinite(radius) and radius > 0.0):
        radius = 1.0        # no extent (a pose collapsed to a point, non-finite bounds): a unit
        #                     sphere, so no matrix holds a NaN (the frame then shows nothing)
    yaw, pitch = math.radians(params.view_yaw), math.radians(params.view_pitch)
    back = np.array([math.cos(pitch) * math.sin(yaw), math.sin(pitch),
                     math.cos(pitch) * math.cos(yaw)])
    world_up = np.array([0.0, 1.0, 0.0])
    right = _unit(np.cross(world_up, back), (math.cos(yaw), 0.0, -math.sin(yaw)))
    up = np.cross(back, right)
    target = center + radius * (params.pan_x * right + params.pan_y * up)
    corners = None
    if bounds is not None and np.all(np.isfinite(bounds)):
        b = np.asarray(bounds, np.float64)
        corners = np.array([[b[i, 0], b[j, 1], b[k, 2]] for i in (0, 1) for j in (0, 1)
                            for k in (0, 1)])
    fit_corners = corners if fit_bounds is not None else None
    if params.projection == "perspective":
        half = math.tan(math.radians(params.fov) / 2.0)
        if fit_corners is not None:
            fit = _box_fit(corners, target, right, up, back, half * aspect, half)
            fit = min(max(fit, 1e-6 * radius), radius / math.sin(math.atan(half * min(1.0, aspect))))
        else:
            fit = radius / math.sin(math.atan(half * min(1.0, aspect)))
        dist = fit * params.distance
        s_block = 2.0 * half * dist / h * block
        lattice, rem = _lattice(target - center, right, up, s_block)
        if params.snap:
            target = center + (lattice[0] * s_block) * right + (lattice[1] * s_block) * up
        eye = (center if params.snap else target) + dist * back
        near, far = _near_far(eye, back, center, radius, corners)
        proj = perspective(params.fov, aspect, near, far)
        ortho = False
    else:
        if fit_corners is not None:
            rel = corners - target
            half = 1.06 * max(float(np.max(np.abs(rel @ right))) / aspect,
                              float(np.max(np.abs(rel @ up))))
            half = max(half, 1e-6 * radius) * params.distance
        else:
            half = radius * params.distance / min(1.0, aspect)
        dist = 3.0 * radius
        s_block = 2.0 * half / h * block
        lattice, rem = _lattice(target - center, right, up, s_block)
        if params.snap:
            target = center + (lattice[0] * s_block) * right + (lattice[1] * s_block) * up
        eye = (center if params.snap else target) + dist * back
        near, far = _near_far(eye, back, center, radius, corners)
        proj = orthographic(half * aspect, half, near, far)
        ortho = True
    view = look_at(eye, eye - back if params.snap else target, world_up)
    offset = (0, 0)
    if params.snap:
        offset = (int(lattice[0]) * block, -int(lattice[1]) * block)
        shift = np.eye(4)        # clip-space translation: x_ndc += -2 ox / W, y_ndc += 2 oy / H
        shift[0, 3] = -2.0 * offset[0] / w
        shift[1, 3] = 2.0 * offset[1] / h
        proj = shift @ proj
    return Camera(view=view, proj=proj, eye=eye, target=target, near=near, far=far, ortho=ortho,
                  fovy=params.fov, half_height=half, aspect=aspect, scene_center=center,
                  scene_radius=radius, right=right, up=up, block_world=s_block,
                  lattice=lattice, remainder=rem, snapped=bool(params.snap),
                  pixel_offset=offset)


def _lattice(rel, right, up, s: float):
    """The pan ``rel`` (world, target - centre) in blocks of world size ``s`` along the view's
    right and up axes: the nearest integers (halves up) and the remainder."""
    if not (s > 0.0 and math.isfinite(s)):
        return (0, 0), (0.0, 0.0)
    a, b = float(rel @ right) / s, float(rel @ up) / s
    i, j = math.floor(a + 0.5), math.floor(b + 0.5)
    return (i, j), (a - i, b - j)
