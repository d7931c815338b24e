"""The viewer's parts, without a window: blit geometry, camera control, screenshots and presets,
the loader thread, the generated panel, the ImGui renderer's texture protocol, shortcuts. The
GPU parts run on a headless EGL context (llvmpipe here) through the same ViewerCore the window
runs."""

from __future__ import annotations

import dataclasses
import json
import threading

import numpy as np
import pytest
from PIL import Image

from pixelview.errors import LoadError
from pixelview.params import STAGES, CameraParams, ChainParams
from pixelview.viewer import camera_control as cc
from pixelview.viewer.blit import fit_rect
from pixelview.viewer.loader import BackgroundLoader
from pixelview.presets import PNG_KEY, load_preset, save_preset, save_screenshot
from pixelview.viewer.shortcuts import SHORTCUTS

def test_fit_rect_integer_scale_centred_and_shrink():
    assert fit_rect((100, 50), (100, 50)) == (0, 0, 100, 50)
    assert fit_rect((100, 50), (350, 170)) == (25, 10, 300, 150)  # 3x, centred
    x, y, w, h = fit_rect((400, 100), (200, 200))  # larger than the area: shrunk, aspect kept
    assert (w, h) == (200, 50) and (x, y) == (0, 75)


def test_camera_orbit_pan_zoom_reset():
    c = CameraParams()
    o = cc.orbit(c, 100, 50)
    assert o.yaw == pytest.approx(c.yaw + 40) and o.pitch == pytest.approx(c.pitch + 20)
    assert cc.orbit(c, 0, 10000).pitch == 89.9  # clamped to the schema
    p = cc.pan(c, 100, 0, 500)
    assert p.pan_x < 0 and p.pan_y == 0  # the scene follows the pointer to the right
    assert cc.pan(c, 0, 500, 500).pan_y == pytest.approx(cc.visible_height(c))
    assert cc.zoom(c, 1).distance == pytest.approx(0.9) and cc.zoom(c, -1).distance > 1
    assert cc.zoom(c, 1e6).distance == 0.01
    moved = c.replace(yaw=3, pitch=4, pan_x=1, distance=3, projection="orthographic")
    assert cc.reset(moved) == CameraParams(projection="orthographic")


def test_screenshot_png_carries_parameters_and_upscales_exactly(tmp_path):
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    params = ChainParams().set("lighting", N=0.37, lights=9).set("pixelate", pixel_size=7)
    path = save_screenshot(img, params, tmp_path / "shots", scale=3)
    assert path.parent == tmp_path / "shots" and path.name.startswith("pixelview-")
    with Image.open(path) as im:
        assert im.size == (21, 15)
        a = np.asarray(im)
        meta = json.loads(im.text[PNG_KEY])
    assert np.array_equal(a, img.repeat(3, axis=0).repeat(3, axis=1))
    assert meta == params.to_dict()
    assert load_preset(path) == params
    second = save_screenshot(img, params, tmp_path / "shots", name=path.name)
    assert second != path and second.exists()  # never overwrites


def test_presets_json_round_trip_and_bad_files(tmp_path):
    params = ChainParams().set("dither", levels=7, mode="none")
    assert load_preset(save_preset(tmp_path / "p.json", params)) == params
    (tmp_path / "bad.json").write_text("{not json")
    (tmp_path / "wrong.json").write_text(json.dumps({"lighting": {"N": 99.0}}))
    Image.new("RGB", (2, 2)).save(tmp_path / "plain.png")
    for name in ("bad.json", "wrong.json", "plain.png", "missing.json"):
        with pytest.raises(LoadError) as e:
            load_preset(tmp_path / name)
        assert "\n" not in str(e.value) and name in str(e.value)


def test_loader_parses_off_the_calling_thread_and_reports_one_line(tmp_path):
    seen = []

    def load(path):
        seen.append(threading.current_thread() is threading.main_thread())
        if "bad" in path:
            raise ValueError("broken\nheader")
        return path.upper()

    loader = BackgroundLoader(load)
    try:
        loader.request("good.obj")
        loader.request("older.obj")  # replaced by the newest request
        loader.request("bad.glb")
        results = []
        while len(results) < 2:
            loader.wait()
            r = loader.poll()
            if r is not None:
                results.append(r)
        assert [r.path for r in results] == ["good.obj", "bad.glb"]
        assert results[0].ok and results[0].scene == "GOOD.OBJ"
        assert results[1].error == "bad.glb: ValueError: broken header"
        assert seen == [False, False] and loader.busy is None
    finally:
        loader.close()


def test_shortcuts_are_unambiguous_and_all_handled(headless_viewer, tmp_path):
    keys = [(s.key, s.ctrl, s.shift) for s in SHORTCUTS]
    assert len(keys) == len(set(keys))
    v = headless_viewer(size=(480, 320), screenshot_dir=str(tmp_path))
    v.frame()
    for s in SHORTCUTS:
        if s.action in ("escape", "fullscreen"):
            continue
        before = (v.core.params, v.core.stage, v.core.show_help, v.core.show_panel,
                  v.core.show_overlay, v.core.browser.purpose, v.core._pending.copy())
        v.core.key(s.key, True, s.ctrl, s.shift)
        v.core.key(s.key, False, s.ctrl, s.shift)
        after = (v.core.params, v.core.stage, v.core.show_help, v.core.show_panel,
                 v.core.show_overlay, v.core.browser.purpose, v.core._pending)
        # no-ops at the defaults, and the animation keys without an animated model (they act
        # on the player: tests/test_viewer_animation.py)
        if s.action not in ("reset_view", "defaults", "toggle_play", "step_forward",
                            "step_back"):
            assert after != before, s
        v.frame()
        v.core.browser.close()
    v.core.apply(show_help=True)
    v.core.key("ESCAPE", True)  # closes the sheet first
    assert not v.core.show_help and not v.core.quit_requested
    v.core.key("ESCAPE", True)
    assert v.core.quit_requested
    assert len(list(tmp_path.glob("*.png"))) == 1  # F12 wrote one screenshot


def test_panel_has_a_widget_for_every_parameter(headless_viewer):
    v = headless_viewer(size=(800, 3000))  # tall enough that nothing is scrolled away
    v.core.panel.expand_all = True
    v.frame(2)
    rects = v.core.panel.rects
    for stage, cls in STAGES.items():
        for f in dataclasses.fields(cls):
            assert f"{stage}.{f.name}" in rects, f"no widget for {stage}.{f.name}"
    for name in ("N", "M", "beta", "pixel_size", "dither_size", "lights"):
        assert f"top.{name}" in rects
    ys = [rects[f"top.{n}"][1] for n in ("N", "M", "beta", "pixel_size", "dither_size", "lights")]
    assert ys == sorted(ys) and max(ys) < min(r[1] for k, r in rects.items()
                                              if k.startswith("lighting."))


def test_clicking_a_slider_changes_the_parameter_and_the_image(headless_viewer):
    v = headless_viewer(size=(800, 500), open_default=True)
    v.frame(3)
    final0 = v.core.frame.read("final").copy()
    x0, y0, x1, y1 = v.core.panel.rects["top.pixel_size"]
    v.click(x0 + 0.5 * (x1 - x0), 0.5 * (y0 + y1))
    v.frame()
    ps = v.core.params.pixelate.pixel_size
    assert 25 <= ps <= 40, ps  # the middle of 1..64
    assert not np.array_equal(v.core.frame.read("final"), final0)


def test_window_shows_the_final_image_pixel_exact(headless_viewer):
    v = headless_viewer(size=(800, 500), open_default=True)
    v.core.apply(show_overlay=False)
    v.frame(2)
    final = v.core.frame.final_rgba8()[..., :3]
    x, y, w, h = v.core.view_rect()
    assert (w, h) == v.core.frame.size
    top = v.size[1] - (y + h)
    shown = v.pixels()[top:top + h, x:x + w]
    assert np.array_equal(shown[: h - 120], final[: h - 120])  # above the message banners


def test_stage_view_draws_each_stage(headless_viewer):
    v = headless_viewer(size=(480, 320), open_default=True)
    v.core.apply(show_overlay=False)
    v.core.apply(message=None)                     # the "loaded ..." banner would cover the view
    images = {}
    for name in v.chain.stage_names:
        v.core.apply(stage=name)
        v.frame()
        assert v.core.error is None
        x, y, w, h = v.core.view_rect()
        images[name] = v.pixels()[v.size[1] - (y + h):, x:].copy()
    depth = images["depth"].astype(int)
    assert (depth[..., 0] == depth[..., 1]).all()  # one channel: drawn grey
    assert len({im.tobytes() for im in images.values()}) == len(images)


def test_drop_loads_models_and_presets(headless_viewer, tmp_path, cube_obj):
    v = headless_viewer(size=(480, 320))
    (tmp_path / "cube.obj").write_text(cube_obj)
    save_preset(tmp_path / "p.json", ChainParams().set("lighting", lights=5))
    v.frame()
    v.core.drop([tmp_path / "p.json"])
    assert v.core.params.lighting.lights == 5
    assert v.core.params.output.size == v.core.render_size()  # the window size stays
    v.core.drop([tmp_path / "cube.obj"])
    v.core.loader.wait()
    v.frame()
    assert v.core.model == str(tmp_path / "cube.obj") and v.core.frame.triangles == 12


def test_imgui_renderer_follows_the_texture_protocol(headless_viewer):
    from imgui_bundle import imgui

    v = headless_viewer(size=(640, 400))
    calls = []
    r = v.core.renderer
    for name in ("_create", "_update", "_destroy"):
        orig = getattr(r, name)
        setattr(r, name, lambda tex, orig=orig, name=name: (calls.append(name), orig(tex)))
    v.frame()
    assert calls[0] == "_create" and r.texture_count == 1
    atlas = v.gpu.tracker.by_owner()["imgui"]
    # text at new sizes rasterises new glyphs into the atlas: updates, or a bigger atlas
    for size in (30.0, 45.0, 60.0, 90.0):
        imgui.get_style().font_size_base = size
        v.frame(3)
    # new glyphs are written into the atlas (WantUpdates); when it is full ImGui asks for a
    # bigger one (WantCreate) and, frames later, frees the old one (WantDestroy)
    assert {"_create", "_update", "_destroy"} <= set(calls), calls
    v.frame(5)
    assert r.texture_count == 1
    assert v.gpu.tracker.by_owner()["imgui"] >= atlas
    big = v.pixels()
    assert (big.max(axis=2) > 200).mean() > 0.02  # large light text on the dark panel
    r.release()
    assert "imgui" not in v.gpu.tracker.by_owner()


def test_a_frame_keeps_no_object_alive(headless_viewer):
    """A viewer frame leaves nothing behind on Python's heap: moderngl keeps the native object
    of every GL object it made (a Scope included) until ``release()``, so a scope left to the
    garbage collector each frame cost 5 blocks (~240 B) a frame: the hour-long soak's RSS rise
    (docs/robustness.md). Blocks counted after a collection; past the warm-up (the frame-time
    history fills for HISTORY frames) a frame may keep well under one."""
    import gc
    import sys

    from pixelview.viewer.overlay import HISTORY

    v = headless_viewer(size=(320, 200))
    v.frame(HISTORY + 20)
    gc.collect()
    before = sys.getallocatedblocks()
    v.frame(300)
    gc.collect()
    grown = sys.getallocatedblocks() - before
    assert grown < 150, f"{grown} Python blocks more after 300 frames"


def test_docs_list_every_shortcut():
    from pathlib import Path

    doc = (Path(__file__).resolve().parent.parent / "docs" / "viewer.md").read_text()
    for s in SHORTCUTS:
        assert f"`{s.label}`" in doc, f"docs/viewer.md does not list {s.label} ({s.doc})"


def test_screenshot_button_writes_the_png_and_says_where(headless_viewer, tmp_path):
    v = headless_viewer(size=(800, 500), screenshot_dir=str(tmp_path / "shots"))
    v.frame(2)
    x0, y0, x1, y1 = v.core.panel.rects["screenshot"]
    v.click((x0 + x1) / 2, (y0 + y1) / 2)
    v.frame()  # the shot is taken after the next chain render, so image and params agree
    shots = list((tmp_path / "shots").glob("pixelview-*.png"))
    assert len(shots) == 1 and v.core.last_screenshot == str(shots[0].resolve())
    assert v.core.message[0] == f"screenshot saved to {shots[0].resolve()}"
    with Image.open(shots[0]) as im:
        assert im.size == v.core.frame.size
        assert ChainParams.from_dict(json.loads(im.text[PNG_KEY])) == v.core.params
