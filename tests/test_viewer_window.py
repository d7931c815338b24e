"""The real application in a real X window (Xvfb), driven from outside.

One viewer process (``python -m pixelview.viewer --demo``) runs for the module. The screen is
captured with ImageMagick's ``import -window root`` (the X server's pixels, not the app's
framebuffer); input is synthetic X input through xdotool (XTEST); the file drop is a real XDND
drag (pixelview/testing/xvfb.py) handled by pyglet's own XDND code. The app reports its state (camera,
model, error, widget rectangles) in ``--state-file``.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from PIL import Image

from pixelview.params import ChainParams

try:
    from . import xvfb  # tests/ as a package
except ImportError:
    import xvfb

pytestmark = [pytest.mark.window, pytest.mark.slow]
WINDOW = (1024, 640)


@pytest.fixture(scope="module")
def viewer(x_display, tmp_path_factory, cube_obj):
    tmp = tmp_path_factory.mktemp("viewer")
    (tmp / "cube.obj").write_text(cube_obj)
    (tmp / "other.obj").write_text(cube_obj)
    (tmp / "bad.glb").write_bytes(b"glTF\x02\x00\x00\x00garbage")
    v = xvfb.ViewerProcess(x_display, tmp, window_size=WINDOW)
    try:
        v.find_window()
        # the default scene is parsed off the render thread: on a busy machine the first frames
        # come before it is uploaded, so wait for the model itself, not for a number of frames
        v.wait(lambda s: s["model"] is not None, 90, "the default scene")
        xdo(v, "mousemove", 700, 300)  # focus follows the pointer (no window manager)
        v.wait_frames(5)
        yield v
    finally:
        v.stop()


def xdo(v, *args):
    return xvfb.xdotool(v.display, *args)


def view_box(state):
    """The image's rectangle in window coordinates (left, top, width, height)."""
    x, y, w, h = state["view_rect"]
    return x, WINDOW[1] - (y + h), w, h


def grab_view(v, state):
    left, top, w, h = view_box(state)
    return np.asarray(xvfb.grab_screen(v.display))[top:top + h, left:left + w]


def settle(v, frames=4):
    return v.wait_frames(frames)


def press(v, *keys):
    xdo(v, "mousemove", 700, 300)
    xdo(v, "key", *keys)
    return settle(v)


def test_window_shows_scene_and_panel(viewer):
    s = settle(viewer)
    screen = np.asarray(xvfb.grab_screen(viewer.display)).astype(int)
    assert viewer.geometry()[2:] == WINDOW
    left, top, w, h = view_box(s)
    assert left >= 300 and (w, h) == tuple(s["render_size"])
    chroma = screen.max(axis=2) - screen.min(axis=2)
    widgets_end = int(max(r[3] for r in s["widgets"].values()))
    assert widgets_end < WINDOW[1] - 100
    panel_bg = chroma[widgets_end + 20:WINDOW[1] - 20, 10:left - 10]
    scene = chroma[top:top + h, left:left + w]
    text = screen.max(axis=2)[top:widgets_end, 10:left - 10]
    assert (panel_bg < 10).mean() > 0.99  # below the widgets: the panel's plain grey
    assert (text > 180).mean() > 0.01  # above: widgets with light text
    colours = np.unique(screen[top:top + h, left:left + w].reshape(-1, 3), axis=0)
    # the bundled scene: dithered colour (many colours), saturated objects (the red sphere, the
    # teal torus, the yellow cube) over a background and a grey tiled ground
    assert len(colours) >= 16 and (scene > 60).mean() > 0.002, (len(colours), (scene > 60).mean())
    assert screen[WINDOW[1]:, :].max() == 0 and screen[:, WINDOW[0]:].max() == 0  # outside: X root


def test_f12_writes_png_with_parameters_and_the_screen_shows_it(viewer):
    before = settle(viewer)["last_screenshot"]
    s = press(viewer, "F12")
    s = viewer.wait(lambda s: s["last_screenshot"] not in (None, before), 20, "a screenshot")
    with Image.open(s["last_screenshot"]) as im:
        img = np.asarray(im.convert("RGB"))
        meta = json.loads(im.text["pixelview"])
    assert img.shape[1::-1] == tuple(s["render_size"])
    assert ChainParams.from_dict(meta) == ChainParams.from_dict(s["params"])
    assert s["message"].startswith("screenshot saved to ")
    shown = grab_view(viewer, s)
    rows, cols = img.shape[0] - 130, img.shape[1] - 330  # clear of the overlay and banners
    assert np.array_equal(shown[:rows, :cols], img[:rows, :cols])  # pixel-exact, upright


def test_left_drag_orbits_the_camera(viewer):
    s0 = settle(viewer)
    img0 = grab_view(viewer, s0)
    xdo(viewer, "mousemove", 650, 350)
    xdo(viewer, "mousedown", 1)
    for i in range(1, 7):
        xdo(viewer, "mousemove", 650 + 10 * i, 350 + 5 * i)
        time.sleep(0.03)
    xdo(viewer, "mouseup", 1)
    s1 = settle(viewer)
    c0, c1 = s0["params"]["camera"], s1["params"]["camera"]
    assert c1["yaw"] - c0["yaw"] == pytest.approx(60 * 0.4, abs=1.0)
    assert c1["pitch"] - c0["pitch"] == pytest.approx(30 * 0.4, abs=1.0)
    assert not np.array_equal(grab_view(viewer, s1), img0)


def test_wheel_zooms_right_drag_pans_r_resets(viewer):
    c0 = settle(viewer)["params"]["camera"]
    xdo(viewer, "mousemove", 650, 350)
    xdo(viewer, "click", 4)  # wheel up: closer
    c1 = settle(viewer)["params"]["camera"]
    assert c1["distance"] == pytest.approx(c0["distance"] * 0.9)
    xdo(viewer, "mousedown", 3)
    for i in range(1, 5):
        xdo(viewer, "mousemove", 650 + 10 * i, 350)
        time.sleep(0.03)
    xdo(viewer, "mouseup", 3)
    c2 = settle(viewer)["params"]["camera"]
    assert c2["pan_x"] < c1["pan_x"] and c2["yaw"] == c1["yaw"]
    c3 = press(viewer, "r")["params"]["camera"]
    assert c3 == ChainParams().camera.to_dict()


def test_drag_on_the_panel_does_not_move_the_camera(viewer):
    c0 = settle(viewer)["params"]["camera"]
    xdo(viewer, "mousemove", 200, 560)
    xdo(viewer, "mousedown", 1)
    xdo(viewer, "mousemove", 260, 590)
    xdo(viewer, "mouseup", 1)
    assert settle(viewer)["params"]["camera"] == c0


def test_clicking_the_pixelsize_slider_changes_the_image(viewer):
    s0 = settle(viewer)
    img0 = grab_view(viewer, s0)
    x0, y0, x1, y1 = s0["widgets"]["top.pixel_size"]
    xdo(viewer, "mousemove", int(x0 + 0.8 * (x1 - x0)), int((y0 + y1) / 2))
    xdo(viewer, "click", 1)
    s1 = settle(viewer)
    ps = s1["params"]["pixelate"]["pixel_size"]
    assert 45 <= ps <= 56 and ps != s0["params"]["pixelate"]["pixel_size"]
    assert not np.array_equal(grab_view(viewer, s1), img0)


def test_xdnd_drop_loads_the_model_and_a_bad_file_keeps_it(viewer):
    s0 = settle(viewer)
    left, top, w, h = view_box(s0)
    cx, cy = left + w // 3, top + h // 2
    img0 = grab_view(viewer, s0)
    log = xvfb.xdnd_drop(viewer.display, viewer.window, cx, cy, [viewer.tmp / "cube.obj"])
    assert "answered SelectionRequest" in log
    s1 = viewer.wait(lambda s: s["model"] == str(viewer.tmp / "cube.obj"), 30, "the model")
    assert s1["model_info"] == "cube.obj: 12 triangles" and s1["error"] is None
    s1 = settle(viewer)
    assert not np.array_equal(grab_view(viewer, s1), img0)  # the model shows (colour)
    xvfb.xdnd_drop(viewer.display, viewer.window, cx, cy, [viewer.tmp / "bad.glb"])
    s2 = viewer.wait(lambda s: s["error"] is not None, 30, "the error")
    assert s2["error"].startswith("bad.glb: ") and "\n" not in s2["error"]
    assert s2["model"] == s1["model"]  # the current model stays
    s2 = settle(viewer)
    screen = np.asarray(xvfb.grab_screen(viewer.display)).astype(int)
    band = screen[WINDOW[1] - 40:WINDOW[1] - 12, left + 20:WINDOW[0] - 40]
    red = (band[..., 0] > 110) & (band[..., 1] < 60) & (band[..., 2] < 60)
    assert red.mean() > 0.5  # the error banner is on screen
    assert "pixelview: file drop at" in viewer.log()  # through on_files_dropped_event


def test_ctrl_o_file_browser_opens_a_model_typed_by_name(viewer):
    s = press(viewer, "ctrl+o")
    assert s["dialog"] == "model"
    x0, y0, x1, y1 = s["dialog_widgets"]["file_name"]
    xdo(viewer, "mousemove", int(x0 + 20), int((y0 + y1) / 2))
    xdo(viewer, "click", 1)
    settle(viewer, 2)
    xdo(viewer, "type", "--delay", "30", "other.obj")
    s = settle(viewer)
    x0, y0, x1, y1 = s["dialog_widgets"]["ok"]
    xdo(viewer, "mousemove", int((x0 + x1) / 2), int((y0 + y1) / 2))
    xdo(viewer, "click", 1)
    s = viewer.wait(lambda s: s["model"] == str(viewer.tmp / "other.obj"), 30, "other.obj")
    assert s["dialog"] is None


def test_h_toggles_the_help_sheet(viewer):
    s0 = settle(viewer)
    assert not s0["show_help"]
    img0 = grab_view(viewer, s0)
    s1 = press(viewer, "h")
    assert s1["show_help"] and not np.array_equal(grab_view(viewer, s1), img0)
    assert not press(viewer, "h")["show_help"]


def test_resize_reallocates_the_targets(viewer):
    s0 = settle(viewer)
    xdo(viewer, "windowsize", viewer.window, 800, 520)
    s1 = viewer.wait(lambda s: s["window_size"] == [800, 520] and s["render_size"] and
                     s["render_size"] != s0["render_size"], 20, "the resize")
    s1 = settle(viewer)
    assert s1["render_size"] == s1["view_rect"][2:]
    assert s1["gpu_bytes"] < s0["gpu_bytes"]
    xdo(viewer, "windowsize", viewer.window, *WINDOW)
    s2 = viewer.wait(lambda s: s["window_size"] == list(WINDOW), 20, "the resize back")
    s2 = settle(viewer)
    assert s2["render_size"] == s0["render_size"] and s2["gpu_bytes"] == s0["gpu_bytes"]
