"""Stepped rotation (``camera.yaw_step`` / ``pitch_step``; docs/beyond.md, "Stepped rotation"):
the orbit moves in whole steps, so every angle between two steps draws the same image (by
construction: the camera is fitted at the angle on its step), in renders, in the viewer's drag
and in the sprite directions."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.sprites import render as sprites
from pixelview.errors import ParamError
from pixelview.params import CameraParams, ChainParams
from pixelview.chain.request import RenderRequest
from pixelview.viewer import camera_control as cam_ctl

from scenes import primitive_scene

SIZE = (96, 64)


@pytest.fixture(scope="module")
def prims(pipeline):
    pipeline.set_scene(primitive_scene())
    yield pipeline


def test_the_view_angle_is_the_nearest_step():
    c = CameraParams(yaw_step=45.0, pitch_step=30.0)
    assert c.replace(yaw=10.0).view_yaw == 0.0
    assert c.replace(yaw=30.0).view_yaw == 45.0
    assert c.replace(yaw=-30.0).view_yaw == -45.0
    assert c.replace(yaw=22.5).view_yaw == 45.0          # halves away from zero
    assert c.replace(yaw=-22.5).view_yaw == -45.0
    assert c.replace(pitch=50.0).view_pitch == 60.0
    assert c.replace(pitch=89.0, pitch_step=60.0).view_pitch == pytest.approx(60.0)
    assert c.replace(pitch=89.0, pitch_step=90.0).view_pitch == 89.9   # clamped to the range
    free = CameraParams(yaw=12.34, pitch=-7.5)
    assert (free.view_yaw, free.view_pitch) == (12.34, -7.5)            # 0 = continuous
    with pytest.raises(ParamError, match="yaw_step"):
        CameraParams(yaw_step=-1.0)


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_between_two_steps_the_image_is_still(prims, projection):
    p = ChainParams().set("output", size=SIZE).set("camera", projection=projection,
                                                   yaw_step=22.5, pitch_step=10.0)
    # lights that turn with the view too (the sprites' request)
    for request in (RenderRequest(), RenderRequest(lights_yaw=40.0)):
        ref = prims.render(p.set("camera", yaw=45.0, pitch=20.0), request).final_rgba8()
        for yaw, pitch in ((34.0, 16.0), (40.1, 24.9), (56.2, 20.0), (45.0, 15.0)):
            img = prims.render(p.set("camera", yaw=yaw, pitch=pitch), request).final_rgba8()
            assert np.array_equal(img, ref), (yaw, pitch)
        # the next step is another view
        nxt = prims.render(p.set("camera", yaw=57.0, pitch=20.0), request).final_rgba8()
        assert not np.array_equal(nxt, ref)
        cont = prims.render(p.set("camera", yaw=40.0, pitch=20.0, yaw_step=0.0,
                                  pitch_step=0.0), request).final_rgba8()
        assert not np.array_equal(cont, ref)           # without steps the angle is the angle


def test_the_viewer_drag_turns_in_whole_steps(headless_viewer):
    v = headless_viewer(size=(640, 400), open_default=True)
    v.core.apply(show_overlay=False, message=None,
                 params=v.core.params.set("camera", yaw=0.0, pitch=20.0, yaw_step=45.0))
    v.frame(2)
    x, y, w, h = v.core.view_rect()
    top = v.size[1] - (y + h)

    def view():
        return v.pixels()[top:top + h, x:x + w].copy()

    still = view()
    cam0 = v.core.frame.camera
    steps = 0
    per_px = cam_ctl.ORBIT_DEG_PER_PX
    cx, cy = x + w // 2, v.size[1] - (y + h // 2)     # the middle of the view
    v.core.mouse_press(cx, cy, 0)
    v.frame()                                      # the press is routed to the camera
    for k in range(int(22.0 / per_px / 5)):        # small drags that stay within the step
        v.core.mouse_drag(cx + 5 + 5 * k, cy, 5, 0)
        v.frame()
        steps += 5
        assert np.array_equal(v.core.frame.camera.view, cam0.view)
        assert np.array_equal(view(), still)
    assert v.core.params.camera.yaw == pytest.approx(steps * per_px)   # the drag is kept
    v.core.mouse_drag(cx + 15 + 5 * k, cy, 10, 0)     # past half a step: the next one
    v.frame()
    v.core.mouse_release(cx + 15 + 5 * k, cy, 0)
    v.frame()
    assert v.core.params.camera.view_yaw == 45.0
    assert not np.array_equal(view(), still)


def test_sprite_directions_are_on_the_steps():
    p = ChainParams().set("camera", yaw=10.0, yaw_step=22.5).set("sprites", directions=8)
    yaws = [yaw for _, _, _, yaw in sprites.views(p)[0]]
    assert yaws == pytest.approx([0.0 + 45.0 * k for k in range(8)])
    p16 = p.set("sprites", directions=16, pitches="12,40").set("camera", pitch_step=15.0)
    cells, pitches = sprites.views(p16)
    assert pitches == (15.0, 45.0)
    assert [yaw for _, _, _, yaw in cells[:16]] == pytest.approx([22.5 * k for k in range(16)])
    with pytest.raises(ParamError, match="yaw_step"):
        sprites.views(p.set("sprites", directions=12))     # 30 degrees: not whole steps
