"""Mouse -> camera: orbit, pan, zoom, reset. Pure functions on ``CameraParams``.

Orbit: a drag of one pixel turns the camera by ``ORBIT_DEG_PER_PX`` degrees (yaw left/right,
pitch up/down, pitch clamped to the schema's range). Pan: the orbit target follows the pointer,
so a drag across the window's height moves it by the visible height (in scene radii, the unit of
``pan_x``/``pan_y``). Zoom: each wheel notch scales ``distance`` by ``ZOOM_PER_NOTCH``.
"""

from __future__ import annotations

import math

from ..params import CameraParams

ORBIT_DEG_PER_PX = 0.4
ZOOM_PER_NOTCH = 0.9


def _bounds(name: str) -> tuple[float, float]:
    m = next(f for f in CameraParams.fields() if f.name == name).metadata
    return float(m["lo"]), float(m["hi"])


def _clamp(name: str, v: float) -> float:
    lo, hi = _bounds(name)
    return min(hi, max(lo, v))


def orbit(cam: CameraParams, dx: float, dy: float) -> CameraParams:
    """Dragging right turns the model right (yaw up); dragging down tilts it towards the
    viewer's top (pitch up)."""
    yaw = cam.yaw + dx * ORBIT_DEG_PER_PX
    lo, hi = _bounds("yaw")
    if not lo <= yaw <= hi:  # keep the yaw inside the schema's range without a jump in view
        yaw = math.remainder(yaw, 360.0)
    return cam.replace(yaw=yaw, pitch=_clamp("pitch", cam.pitch + dy * ORBIT_DEG_PER_PX))


def visible_height(cam: CameraParams) -> float:
    """Height of the view at the orbit target, in scene radii (camera fitted to radius 1)."""
    half = math.radians(cam.fov) * 0.5
    fitted = 1.0 / math.sin(half)
    return 2.0 * cam.distance * fitted * math.tan(half)


def pan(cam: CameraParams, dx: float, dy: float, view_height_px: int) -> CameraParams:
    """The scene follows the pointer: ``dx``/``dy`` in window pixels, y down."""
    k = visible_height(cam) / max(1, view_height_px)
    return cam.replace(pan_x=_clamp("pan_x", cam.pan_x - dx * k),
                       pan_y=_clamp("pan_y", cam.pan_y + dy * k))


def zoom(cam: CameraParams, notches: float) -> CameraParams:
    """Wheel up (positive) moves closer."""
    return cam.replace(distance=_clamp("distance", cam.distance * ZOOM_PER_NOTCH ** notches))


def reset(cam: CameraParams) -> CameraParams:
    """The default view, keeping the projection the user chose."""
    return CameraParams(projection=cam.projection)
