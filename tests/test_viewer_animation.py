"""The viewer's Animation section (docs/animation.md): the headless ViewerCore (the code the
window runs) plays, pauses, steps and scrubs a skinned model, posing without uploading vertex
data; and in a real X window (Xvfb), two screenshots of the playing model at different times
differ in the model's region and nowhere else."""

from __future__ import annotations

import numpy as np
import pytest

from loader_util import MODELS

GREENMAN = MODELS / "animated" / "greenman" / "greenman.glb"
needs = pytest.mark.skipif(not GREENMAN.is_file(), reason="animated test models missing")


def view(v):
    x, y, w, h = v.core.view_rect()
    return v.pixels()[v.size[1] - (y + h):v.size[1] - y, x:x + w]


@needs
def test_the_player_plays_pauses_steps_and_poses_without_uploads(headless_viewer):
    v = headless_viewer(model=str(GREENMAN))
    v.core.loader.wait()
    v.frame(2)
    st = v.core.state()["animation"]
    assert st["clips"] == ["0_pose", "1_idle", "2_move", "3_attack"]
    assert st["playing"] and st["clip"] == 0
    v.core.player.select(2)
    v.core.apply(show_overlay=False)
    v.core.key("SPACE", True)                      # pause
    assert not v.core.player.playing
    v.frame(2)
    bytes0 = v.gpu.tracker.bytes
    a = view(v).copy()
    t0 = v.core.player.time
    for _ in range(5):
        v.core.key("PERIOD", True)                 # one frame forward
    assert v.core.player.time == pytest.approx(t0 + 5 / 30, abs=1e-9)
    v.frame(2)
    b = view(v).copy()
    assert not np.array_equal(a, b), "the pose changed the picture"
    assert v.gpu.tracker.bytes == bytes0, "posing allocates nothing"
    v.core.key("COMMA", True)
    assert v.core.player.time == pytest.approx(t0 + 4 / 30, abs=1e-9)
    v.core.key("SPACE", True)
    v.frame(3)
    assert v.core.player.playing and v.core.player.time > t0 + 4 / 30
    # a clip played once stops at its end; Space plays it again from the start
    p = v.core.player
    p.loop, p.time = False, p.duration - 1e-3
    v.frame(3)
    assert not p.playing and p.time == p.duration
    p.toggle()
    assert p.playing and p.time == 0.0


@pytest.mark.window
@pytest.mark.slow
@needs
def test_window_screenshots_of_the_playing_model_differ_only_in_its_region(x_display, tmp_path):
    try:
        from . import xvfb
    except ImportError:
        import xvfb
    win = (1024, 640)
    v = xvfb.ViewerProcess(x_display, tmp_path, str(GREENMAN), "--clip", "2_move",
                           window_size=win)
    try:
        v.find_window()
        v.wait(lambda s: s["model"] == str(GREENMAN) and s["animation"]["playing"]
               and s["animation"]["clip"] == 2, 90, "the walk playing")
        xvfb.xdotool(v.display, "mousemove", 700, 300)
        xvfb.xdotool(v.display, "key", "i")                    # the statistics overlay off
        v.wait(lambda s: s["message"] is None and s["animation"]["time"] > 0.2, 60,
               "the load banner gone, some playing")
        xvfb.xdotool(v.display, "key", "space")                # pause
        s1 = v.wait(lambda s: not s["animation"]["playing"] and s["animation"]["posed"], 30,
                    "paused")
        s1 = v.wait_frames(3)
        shot1 = np.asarray(xvfb.grab_screen(v.display)).astype(int)[:win[1], :win[0]]
        for _ in range(6):
            xvfb.xdotool(v.display, "key", "period")
        s2 = v.wait(lambda s: s["animation"]["posed"] and
                    abs(s["animation"]["time"] - s1["animation"]["time"]) > 0.1, 30, "stepped")
        s2 = v.wait_frames(3)
        shot2 = np.asarray(xvfb.grab_screen(v.display)).astype(int)[:win[1], :win[0]]
    finally:
        v.stop()
    x, y, w, h = s2["view_rect"]
    top = win[1] - (y + h)
    diff = np.abs(shot1 - shot2).max(axis=2) > 0
    inside = np.zeros_like(diff)
    inside[top:top + h, x:x + w] = True
    ax0, ay0, ax1, ay1 = (int(round(c)) for c in s2["animation"]["rect"])
    anim_box = np.zeros_like(diff)
    anim_box[max(0, ay0):ay1, max(0, ax0):ax1] = True      # its time slider moved
    assert diff[inside].any(), "the model moved between the screenshots"
    assert not diff[~inside & ~anim_box].any(), "nothing outside the view changed"
    # inside the view only the model's pixels changed: every changed pixel shows the model in
    # one of the screenshots (differs from the background colour)
    view1, view2 = shot1[top:top + h, x:x + w], shot2[top:top + h, x:x + w]
    colours, counts = np.unique(view1.reshape(-1, 3), axis=0, return_counts=True)
    bg = colours[np.argmax(counts)]
    model = (np.abs(view1 - bg).max(axis=2) > 0) | (np.abs(view2 - bg).max(axis=2) > 0)
    d = diff[top:top + h, x:x + w]
    assert (d & ~model).sum() == 0
    ys, xs = np.nonzero(d)
    assert (xs.max() - xs.min()) < 0.8 * w and (ys.max() - ys.min()) < 0.8 * h
