"""A 2-D image as the chain's display colour, plus its greyscale (``Pipeline.stylize``)."""

from __future__ import annotations

import moderngl
import numpy as np

from ..color import to_codes
from .base import Pass, Target
from .outputs import Output, read_float, read_unorm


class ImageInput(Pass):
    """Uploads an image as 8-bit sRGB codes (as the lighting writes C) and its greyscale."""

    name = "image_input"
    outputs = (Output("color", read_unorm, view="never"),
               Output("gray", read_float, range=(0.0, 255.0)))

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.color = Target(self.res, 4, "f1")     # 8-bit sRGB codes, as the lighting writes C
        self.gray = Target(self.res, 1, "f4")

    def _upload(self, rgba: np.ndarray) -> None:
        """``rgba``: H x W x 4, float sRGB in 0..1 or uint8 codes (alpha = coverage)."""
        h, w = rgba.shape[:2]
        if rgba.dtype == np.uint8:
            codes = np.ascontiguousarray(rgba)
        else:
            codes = to_codes(rgba)
        self.color.ensure((w, h)).write(codes.tobytes())
        self._gray_of(self.color.texture, self.gray)

    def run(self, step, ctx) -> None:
        """The upload step: ``ctx.image`` goes up (None: the image of the last upload stays,
        ``Pipeline.restylize``); the colour and its greyscale are the stages after it."""
        if ctx.image is not None:
            self._upload(ctx.image)
            ctx.tick("upload")
        ctx.keep("color", self.color.texture)
        ctx.keep("gray", self.gray.texture)

    def _gray_of(self, color, target: Target) -> moderngl.Texture:
        target.ensure(color.size)
        self.fullscreen("gray.frag").draw(target.fbo, {"u_color": color})
        return target.texture


class GrayPass(Pass):
    """``gray = 255 mean(C)`` of an RGBA texture (the block grid's, for edges on blocks)."""

    name = "gray"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f4")

    def render(self, color) -> moderngl.Texture:
        self.out.ensure(color.size)
        self.fullscreen("gray.frag").draw(self.out.fbo, {"u_color": color})
        return self.out.texture
