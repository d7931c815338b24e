"""A shader's defines and uniforms are what its files declare: a misspelt one is an error, not
a silently different program; the draw observer belongs to one GPU, not to a class."""

from __future__ import annotations

import pytest

from pixelview.errors import GPUError
from pixelview.gpu.shaders import interface
from pixelview.passes.base import Pass, Target


def test_interface_reads_the_files():
    defines, uniforms = interface("lighting.frag")
    assert {"WRITE_LIT", "LIGHT_COUNT", "TOON_BANDS"} <= defines
    assert {"u_albedo", "u_normal_depth", "u_srgb_lut", "Lights"} <= uniforms


class _Probe(Pass):
    name = "probe"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f4")


def test_misspelt_define_and_uniform_are_errors(gpu):
    with gpu.activate():
        p = _Probe(gpu)
        try:
            with pytest.raises(GPUError, match="reads no define PIXEL_PP"):
                p.fullscreen("upscale.frag", {"PIXEL_PP": 4})
            fs = p.fullscreen("upscale.frag", {"PIXEL_P": 4})
            p.out.ensure((4, 4))
            with pytest.raises(GPUError, match="declares no uniform 'u_block'"):
                fs.draw(p.out.fbo, {"u_block": p.out.texture})
        finally:
            p.release()


def test_draw_observers_are_per_gpu_and_scoped(gpu, gpu33):
    seen = []
    with gpu.activate():
        p = _Probe(gpu)
        try:
            fs = p.fullscreen("gray.frag")
            src = Target(p.res, 4, "f1")
            src.ensure((4, 4))
            p.out.ensure((4, 4))
            with gpu.observe(lambda f, fbo, tex: seen.append(f.fragment)):
                assert gpu33.draw_observers == ()
                fs.draw(p.out.fbo, {"u_color": src.texture})
            fs.draw(p.out.fbo, {"u_color": src.texture})
        finally:
            p.release()
    assert seen == ["gray.frag"] and gpu.draw_observers == ()
