"""What a pass declares it produces: the stages a frame can hold, how each is read back, and how
a stage view shows it.

Each pass class lists its ``outputs``; ``Pipeline`` collects them in chain order, and that
collection, not a hand-kept list, is the set of stage names the viewer offers (``view``:
'always' = listed in every frame, 'when_run' = listed when the frame ran it, 'never' = readable
but not a stage view of its own).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..gpu.context import read_texture

VIEWS = ("always", "when_run", "never")


def read_rgb(t):
    return read_texture(t)[..., :3].astype(np.float32)


def read_channel(i):
    return lambda t: read_texture(t)[..., i].astype(np.float32)


def read_float(t):
    return read_texture(t).astype(np.float32)


def read_unorm(t):
    return read_texture(t).astype(np.float32) / 255.0


def read_unorm_rgb(t):
    return read_texture(t)[..., :3].astype(np.float32) / 255.0


def read_edge(t):
    a = read_texture(t)
    return ((a[..., 0] if a.ndim == 3 else a) > 127).astype(np.float32)


@dataclass(frozen=True)
class Output:
    """One stage: ``read(texture)`` gives it as float32, y-down, in the units of
    docs/algorithm.md; ``channel``: the channel of the texture that holds it (-1: all of them;
    a stage view shows one channel grey); ``range``: the values a stage view maps to black and
    white."""

    name: str
    read: Callable
    view: str = "always"
    channel: int = -1
    range: tuple = (0.0, 1.0)

    def __post_init__(self) -> None:
        if self.view not in VIEWS:
            raise ValueError(f"output {self.name}: view must be one of {VIEWS}")

    def __call__(self, texture) -> np.ndarray:
        return self.read(texture)


def collect(passes) -> dict:
    """name -> Output of every pass in ``passes`` (chain order; the first declaration of a
    name wins: an image input and the lighting both write 'gray')."""
    out: dict = {}
    for p in passes:
        for o in getattr(p, "outputs", ()):
            out.setdefault(o.name, o)
    return out
