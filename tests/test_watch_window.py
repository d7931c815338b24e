"""The viewer follows its model on disk (issue 12, docs/watch.md), in a real X window (Xvfb):
a model rewritten on disk shows up without a restart (screenshots before and after differ), the
camera and the parameters stay, a broken file shows its error and the last good model stays, a
deleted file is reported and its model stays, the panel's toggle switches the watch. Every wait
is for a state the viewer reports (``--state-file``)."""

from __future__ import annotations

import os

import numpy as np
import pytest

try:
    from . import xvfb  # tests/ as a package
except ImportError:
    import xvfb
from test_watch import PYRAMID_OBJ, wait_until

pytestmark = [pytest.mark.window, pytest.mark.slow]
WINDOW = (1024, 640)


def grab_view(v, state):
    x, y, w, h = state["view_rect"]
    top = WINDOW[1] - (y + h)
    return np.asarray(xvfb.grab_screen(v.display))[top:top + h, x:x + w]


@pytest.fixture()
def watched(x_display, tmp_path, cube_obj):
    model = tmp_path / "model.obj"
    model.write_text(cube_obj)
    v = xvfb.ViewerProcess(x_display, tmp_path, str(model), "--watch", "--yaw", "100",
                           window_size=WINDOW)
    try:
        v.find_window()
        v.wait(lambda s: s["model_info"] == "model.obj: 12 triangles", 90, "the model")
        yield v, model
    finally:
        v.stop()


def test_a_model_rewritten_on_disk_shows_up_without_a_restart(watched, cube_obj):
    v, model = watched
    s0 = v.wait_frames(3)
    assert s0["watch"]["enabled"] and str(model) in s0["watch"]["files"]
    before = grab_view(v, s0)
    # rewritten as editors do (a temporary file renamed over the model), repeated until seen
    def rewrite():
        tmp = model.with_name("model.obj.tmp")
        tmp.write_text(PYRAMID_OBJ)
        os.replace(tmp, model)
    s1 = None
    def reloaded():
        nonlocal s1
        s1 = v.state()
        return s1 and s1["model_info"] == "model.obj: 6 triangles"
    wait_until(reloaded, 60, "the reload", act=rewrite, every=5.0)
    assert s1["watch"]["reloads"] >= 1 and s1["error"] is None
    assert s1["params"]["camera"] == s0["params"]["camera"]      # the camera stays
    assert s1["params"]["camera"]["yaw"] == 100
    s1 = v.wait_frames(3)
    assert not np.array_equal(grab_view(v, s1), before)

    # broken: the error is shown, the last good model stays
    model.write_text("v 0 0 0\nf 1 1\n")
    s2 = v.wait(lambda s: s["error"] is not None, 60, "the error")
    assert s2["error"].startswith("model.obj: ") and "\n" not in s2["error"]
    assert s2["model_info"] == "model.obj: 6 triangles"
    # deleted: said, the model stays
    model.unlink()
    s3 = v.wait(lambda s: s["watch"]["missing"], 60, "the deletion")
    assert "deleted or renamed" in s3["error"] and s3["model_info"] == "model.obj: 6 triangles"
    # back: loaded again
    model.write_text(cube_obj)
    v.wait(lambda s: s["model_info"] == "model.obj: 12 triangles" and s["error"] is None, 60,
           "the model back")


def test_the_panel_toggle_switches_the_watch(watched):
    v, _ = watched
    s = v.wait_frames(3)
    x0, y0, x1, y1 = s["widgets"]["watch"]
    xvfb.xdotool(v.display, "mousemove", int(x0 + 8), int((y0 + y1) / 2))
    xvfb.xdotool(v.display, "click", 1)
    s = v.wait(lambda s: not s["watch"]["enabled"], 30, "the watch off")
    assert s["watch"]["files"] == []
    xvfb.xdotool(v.display, "click", 1)
    v.wait(lambda s: s["watch"]["enabled"] and s["watch"]["files"], 30, "the watch on")


def test_clicking_an_object_selects_it_and_the_panel_edits_it(watched):
    """Per-object settings (docs/objects.md): a left click on the model picks it through the
    ID buffer; the objects section then edits it (outline off), which shows in the view and is
    kept in the parameters a preset saves."""
    v, _ = watched
    s0 = v.wait_frames(3)
    x, y, w, h = s0["view_rect"]
    cx, cy = x + w // 2, WINDOW[1] - (y + h // 2)
    xvfb.xdotool(v.display, "mousemove", cx, cy)
    xvfb.xdotool(v.display, "click", 1)
    s1 = v.wait(lambda s: s["selected_object"] == 1, 30, "the object selected")
    before = grab_view(v, v.wait(lambda s: "objects.outline" in s["widgets"], 30, "the editor"))
    s1 = v.state()
    x0, y0, x1, y1 = s1["widgets"]["objects.outline"]
    xvfb.xdotool(v.display, "mousemove", int(x0 + 8), int((y0 + y1) / 2))
    xvfb.xdotool(v.display, "click", 1)
    s2 = v.wait(lambda s: s["params"].get("objects"), 30, "the object's settings")
    (name, settings), = s2["params"]["objects"].items()
    assert settings == {"outline": False}
    s2 = v.wait_frames(3)
    assert not np.array_equal(grab_view(v, s2), before)
