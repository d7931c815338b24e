"""Draws a chain texture to the window: nearest-neighbour, integer scale where it fits, centred,
row 0 of the texture (the image top) at the top of the window."""

from __future__ import annotations

import moderngl

_SAMPLEABLE = {"f1", "f2", "f4"}  # what a sampler2D can read; integer textures cannot


def fit_rect(image_size, area_size) -> tuple[int, int, int, int]:
    """Where an image goes in an area: ``(x, y, w, h)`` with x, y from the area's bottom-left.

    The largest integer scale that fits; an image larger than the area is shrunk to fit
    (keeping its aspect), the only case that is not an integer scale.
    """
    iw, ih = max(1, int(image_size[0])), max(1, int(image_size[1]))
    aw, ah = max(1, int(area_size[0])), max(1, int(area_size[1]))
    k = min(aw // iw, ah // ih)
    if k >= 1:
        w, h = iw * k, ih * k
    else:
        s = min(aw / iw, ah / ih)
        w, h = max(1, int(iw * s)), max(1, int(ih * s))
    return (aw - w) // 2, (ah - h) // 2, w, h


class ScreenBlit:
    """One program and an attribute-less vertex array; ``draw`` puts a texture in a rect."""

    def __init__(self, gpu) -> None:
        self.gpu = gpu
        self.res = gpu.resources("viewer blit")
        self.program = gpu.shaders.program("viewer/fullscreen.vert", "viewer/blit.frag", pin=True)
        self.vao = self.res.vertex_array(self.program, [])

    def draw(self, tex: moderngl.Texture, framebuffer: moderngl.Framebuffer, rect,
             value_range=(0.0, 1.0), flip_y: bool = True, channel: int = -1,
             shift=(0.0, 0.0), crop=(1.0, 1.0)) -> bool:
        """Draw ``tex`` into ``rect`` of ``framebuffer``. False (nothing drawn) for a texture a
        float sampler cannot read (integer formats). ``shift``: move the image by this many
        texels (x right, y down; a snapped camera's sub-block remainder), the edge texels
        repeated into the uncovered strip. ``crop``: the part of the texture (from its top-left,
        as fractions of its size) that ``rect`` shows: the block image of a final image whose
        size is not a multiple of PixelSize (``Frame.final_crop``)."""
        if tex.dtype not in _SAMPLEABLE:
            return False
        old_filter = tex.filter
        old_repeat = (tex.repeat_x, tex.repeat_y)
        tex.repeat_x = tex.repeat_y = False
        if "shift" in self.program:
            self.program["shift"] = (float(shift[0]) / tex.width, float(shift[1]) / tex.height)
        if "crop" in self.program:
            self.program["crop"] = (float(crop[0]), float(crop[1]))
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        tex.use(0)
        self.program["tex"] = 0
        self.program["channels"] = tex.components if channel < 0 else 1
        if "channel" in self.program:
            self.program["channel"] = int(channel)
        self.program["value_range"] = tuple(float(v) for v in value_range)
        self.program["flip_y"] = flip_y
        old_viewport = framebuffer.viewport
        framebuffer.use()
        framebuffer.viewport = tuple(int(v) for v in rect)
        self.vao.render(moderngl.TRIANGLES, vertices=3)
        framebuffer.viewport = old_viewport
        tex.filter = old_filter
        tex.repeat_x, tex.repeat_y = old_repeat
        return True

    def release(self) -> None:
        self.res.release()
