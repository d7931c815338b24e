"""Automatic point lights around the scene (docs/algorithm.md, stage 1).

Light 0 is a key light above and to the right of the default view; lights 1..n-1 follow a
Fibonacci spiral over the sphere of radius 2.5 x the scene radius, upper hemisphere first. Lights
are fixed in world space. Intensities follow the spec: ``I_i = I * d_i^2 / n`` (diffuse, so ``I``
is the irradiance a light delivers at the scene centre) and ``Ip_i = Ip / n`` (specular), with
``n`` the light count when ``normalize`` is on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..params import LightingParams

KEY_DIRECTION = np.array([0.55, 0.75, 0.65])  # up, right and in front of the default camera


@dataclass(frozen=True)
class Lights:
    positions: np.ndarray   # n x 3 float64, world space
    I: np.ndarray           # n, diffuse intensity (eq. 1's I, already scaled)
    Ip: np.ndarray          # n, specular intensity (eq. 2's Ip, already scaled)

    def __len__(self) -> int:
        return int(self.positions.shape[0])


def light_directions(n: int) -> np.ndarray:
    """n unit vectors: the key direction, then a Fibonacci spiral, upper hemisphere first."""
    key = KEY_DIRECTION / np.linalg.norm(KEY_DIRECTION)
    if n == 1:
        return key[None]
    m = n - 1
    golden = math.pi * (3.0 - math.sqrt(5.0))
    dirs = []
    for i in range(m):
        y = 1.0 - (i + 0.5) / m * 2.0 if m > 1 else 0.5   # from top to bottom
        r = math.sqrt(max(0.0, 1.0 - y * y))
        a = golden * i + 0.7
        dirs.append((r * math.cos(a), y, r * math.sin(a)))
    return np.vstack([key[None], np.array(dirs)])


def place_lights(params: LightingParams, center: np.ndarray, radius: float) -> Lights:
    n = int(params.lights)
    d = 2.5 * float(radius)
    pos = np.asarray(center, np.float64)[None] + d * light_directions(n)
    norm = float(n) if params.normalize else 1.0
    I = np.full(n, params.I * d * d / norm)
    Ip = np.full(n, params.Ip / norm)
    return Lights(positions=pos, I=I, Ip=Ip)


def turn_lights(lights: Lights, center, degrees: float) -> Lights:
    """The lights rotated about the world up axis through ``center`` (as the orbit turns the
    camera by a yaw of ``degrees``)."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    ctr = np.asarray(center, np.float64)
    pos = (lights.positions - ctr) @ R.T + ctr
    return Lights(positions=pos, I=lights.I, Ip=lights.Ip)
