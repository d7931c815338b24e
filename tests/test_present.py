"""The path to the screen (issue 13): the final image presented from its block image must be the
same pixels as the W x H upscale pass, in the window (one nearest-neighbour draw of the block
image, cropped to the frame and shifted by a snapped camera's remainder) and headless (the block
image read back and repeated on the CPU)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.gpu.context import read_texture
from pixelview.params import ChainParams
from pixelview.chain.request import RenderRequest
from pixelview.viewer.blit import ScreenBlit, fit_rect


def _frame(pipeline, size, P, present):
    params = ChainParams().set("output", size=size).set("pixelate", pixel_size=P)
    params = params.set("lighting", resolution="block")
    return pipeline.render(params, RenderRequest(present=present))


@pytest.mark.parametrize("size,P", [((96, 64), 4), ((101, 67), 4), ((90, 70), 7), ((64, 48), 1)])
def test_headless_read_of_the_block_image_is_the_upscale_pass(pipeline, size, P):
    gpu_img = _frame(pipeline, size, P, "gpu").final_rgba8()
    frame = _frame(pipeline, size, P, "blocks")
    assert frame.presents_blocks == (P > 1)
    assert "final" in frame.stages
    cpu_img = frame.final_rgba8()
    assert cpu_img.shape == gpu_img.shape == (size[1], size[0], 4)
    assert np.array_equal(cpu_img, gpu_img)
    assert np.array_equal(frame.read("final"), gpu_img.astype(np.float32) / 255.0)
    # something that asks for the texture still gets the W x H one, made on demand
    with pipeline.gpu.activate():
        assert np.array_equal(read_texture(frame.final), gpu_img)
    assert not frame.presents_blocks


@pytest.mark.parametrize("size,P,area,shift", [
    ((101, 67), 4, (303, 201), (0.0, 0.0)),    # integer scale 3, partial blocks right / bottom
    ((96, 64), 4, (250, 190), (1.5, -2.0)),    # a snapped camera's remainder
    ((90, 70), 7, (61, 47), (0.0, 0.0)),       # shrunk to fit: the one non-integer scale
])
def test_window_draw_of_the_block_image_is_the_upscaled_image(gpu, pipeline, size, P, area,
                                                              shift):
    with gpu.activate():
        blit = ScreenBlit(gpu)
    res = gpu.resources("test present")
    try:
        shown = []
        for present in ("gpu", "blocks"):
            frame = _frame(pipeline, size, P, present)
            with gpu.activate():
                fbo = res.framebuffer([res.texture(area, 4)])
                fbo.clear(0.2, 0.3, 0.4, 1.0)
                rect = fit_rect(frame.size, area)
                if present == "gpu":
                    k = frame.final.size[0] / frame.size[0]
                    blit.draw(frame.final, fbo, rect, shift=(shift[0] * k, shift[1] * k))
                else:
                    assert frame.presents_blocks
                    blocks = frame.stage_texture("final_blocks")
                    blit.draw(blocks, fbo, rect, crop=frame.final_crop,
                              shift=(shift[0] / P, shift[1] / P))
                    assert frame.presents_blocks          # no W x H image was made
                shown.append(np.frombuffer(fbo.read(components=4), np.uint8).copy())
        assert np.array_equal(shown[0], shown[1])
    finally:
        with gpu.activate():
            res.release()
            blit.release()


def test_the_viewer_draws_the_block_image_without_making_the_upscale(headless_viewer):
    v = headless_viewer(size=(640, 400), open_default=True)
    v.core.apply(show_overlay=False)
    v.frame(2)
    frame = v.core.frame
    assert frame.presents_blocks          # the W x H image was never made for the window
    final = frame.final_rgba8()[..., :3]
    x, y, w, h = v.core.view_rect()
    top = v.size[1] - (y + h)
    shown = v.pixels()[top:top + h, x:x + w]
    assert np.array_equal(shown[: h - 120], final[: h - 120])  # above the message banners
