"""Motion vectors (docs/algorithm.md, "Motion vectors"): the G-buffer writes, per pixel, where
the surface point it shows was in the previous frame: its screen position (full-frame pixels, x
right, y down) and view depth under the previous pose (node transforms, joint matrices, morph
weights) and the previous camera (``gbuffer.frag``, ``MOTION_OUT``).

A rigid item's previous position is its own vertex through its previous transform; a deforming
item's vertices are posed for the previous pose on the CPU in float64 (``scene.animation
.deform``, the production posing the deform pass matches to float32 rounding) and written to a
buffer of its own once per frame that asks for motion (a viewer or a bench that wants them pays
one CPU deform per deforming item; a frame without them pays nothing)."""

from __future__ import annotations

import numpy as np

from ..gpu.context import float32
from ..scene.animation import deform


class MotionVectors:
    """The previous-pose inputs of a ``SceneGPU``'s items: buffers for the deforming ones,
    matrices for this frame (``prepare``); released with the scene."""

    def __init__(self, scene_gpu) -> None:
        self.sg = scene_gpu
        self.res = scene_gpu.gpu.resources("motion vectors")
        self.buffers: dict = {}
        self.model_views: list = []
        self.proj = np.eye(4)
        self.size = (1, 1)

    def _buffer(self, index: int, n: int):
        buf = self.buffers.get(index)
        if buf is None:
            buf = self.buffers[index] = self.res.buffer(reserve=max(n, 1) * 12)
        return buf

    def attributes(self, index: int, g) -> list:
        """The previous-position attribute of item ``index`` (``g``)."""
        if g.item.deforms:
            return [(self._buffer(index, int(g.item.positions.shape[0])), "3f",
                     "in_prev_position")]
        return [(g.content[0][0], "3f", "in_prev_position")]

    def prepare(self, prev_items, prev_camera, size) -> None:
        """The previous pose's items (``scene.animation.pose(...).items``, the uploaded ones'
        order) and camera (a ``scene.camera.Camera``) for a frame of ``size`` pixels."""
        self.model_views = []
        for i, (g, it) in enumerate(zip(self.sg.items, prev_items)):
            mv = np.nan_to_num(prev_camera.view @ np.asarray(it.transform, np.float64))
            self.model_views.append(mv)
            if g.item.deforms:
                p = np.nan_to_num(deform(it, local=True))
                self._buffer(i, len(p)).write(np.ascontiguousarray(p, np.float32).tobytes())
        self.proj = np.asarray(prev_camera.proj, np.float64)
        self.size = tuple(float(v) for v in size)

    def set_uniforms(self, index: int, prog) -> None:
        prog["u_prev_model_view"].value = tuple(float32(self.model_views[index].T).ravel())
        prog["u_prev_proj"].value = tuple(float32(self.proj.T).ravel())
        prog["u_full_size"].value = self.size

    def release(self) -> None:
        self.res.release()
        self.buffers.clear()
