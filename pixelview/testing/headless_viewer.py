"""The viewer's ``ViewerCore`` (the code the window runs) on a headless EGL context, drawing
into an offscreen framebuffer of the window's size: what the viewer tests and the soak command
drive instead of a window."""

from __future__ import annotations

import numpy as np

from ..chain.pipeline import Pipeline
from ..gpu.context import GPU
from ..scene.readers.load import load_scene
from ..viewer.core import ViewerCore, ViewerOptions


class HeadlessViewer:
    """The viewer's ``ViewerCore`` (the code the window runs) on an EGL context, drawing into an
    offscreen framebuffer of the window's size instead of a window."""

    def __init__(self, size=(800, 500), **options) -> None:
        self.gpu = GPU.headless()
        self._current = self.gpu.activate()   # a window's context is always current: so is this
        self._current.__enter__()
        self.size = tuple(size)
        self.target_res = self.gpu.resources("test window")
        self.target_tex = self.target_res.texture(self.size, 4)
        self.target = self.target_res.framebuffer([self.target_tex])
        self.chain = self.pipeline = Pipeline(self.gpu)
        options.setdefault("open_default", False)
        self.core = ViewerCore(self.gpu, self.chain, load_scene,
                               ViewerOptions(window_size=self.size, **options))
        if options["open_default"]:      # the bundled scene, loaded before the test starts
            self.core.loader.wait()
            self.frame()

    def frame(self, n: int = 1, dt: float = 1 / 60) -> None:
        for _ in range(n):
            self.core.render(self.target, dt)

    def pixels(self):
        """The 'window' as H x W x 3 uint8, row 0 = top (as an X screenshot would be)."""
        raw = self.target.read(components=3, alignment=1)
        return np.frombuffer(raw, np.uint8).reshape(self.size[1], self.size[0], 3)[::-1]

    def click(self, x: float, y: float, button: int = 0) -> None:
        self.core.mouse_move(x, y)
        self.frame()
        self.core.mouse_press(x, y, button)
        self.frame()
        self.core.mouse_release(x, y, button)
        self.frame()

    def release(self) -> None:
        self.core.release()
        self.chain.release()
        self.target_res.release()
        self._current.__exit__(None, None, None)
        self.gpu.release()
