"""Sprite sheets, buffer export and the viewer's new panel items (docs/algorithm.md: "Sprite
sheets", "Buffer export"; docs/viewer.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from pixelview import cli
from pixelview.sprites import render as sprites
from pixelview.palettes import load_palette, palette_codes
from pixelview.params import ChainParams

from scenes import primitive_scene


def sprite_base(**sp):
    p = ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
    return p.set("sprites", **{"directions": 4, "pitches": "10,40", "sprite_size": 24, **sp})


def test_atlas_parses_and_every_rectangle_holds_its_sprite(pipeline, tmp_path):
    pipeline.set_scene(primitive_scene())
    p = sprite_base().set("dither", palette="pico8")
    sheet = sprites.render_sheet(pipeline, p, "prims")
    written = sprites.write_sheet(sheet, tmp_path / "sheet.png", p)
    atlas = json.loads((tmp_path / "sheet.json").read_text())
    img = np.asarray(Image.open(tmp_path / "sheet.png").convert("RGBA"))
    assert atlas["meta"]["image"] == "sheet.png" and atlas["meta"]["format"] == "RGBA8888"
    assert atlas["meta"]["size"] == {"w": img.shape[1], "h": img.shape[0]} == {"w": 96, "h": 48}
    assert len(atlas["frames"]) == 8 and len(atlas["meta"]["frameTags"]) == 8
    pal = {tuple(c) for c in palette_codes(load_palette("pico8"))}
    oc = tuple(palette_codes(np.array([p.pixelate.outline_color]))[0])
    seen = set()
    for (name, fr), f in zip(atlas["frames"].items(), sheet.frames):
        key, (x, y), pitch, yaw = f.name, f.rect[:2], f.view.pitch, f.view.yaw
        r = fr["frame"]
        assert name == key and (r["x"], r["y"], r["w"], r["h"]) == (x, y, 24, 24)
        cell = img[y:y + 24, x:x + 24]
        # the right sprite: the same view rendered on its own
        alone = sprites.render_view(pipeline, p, pitch, yaw)
        assert np.array_equal(cell, alone), name
        assert cell[0, 0, 3] == 0 and (cell[..., 3] == 255).mean() > 0.1   # transparent rim
        opaque = {tuple(c) for c in cell[cell[..., 3] == 255][:, :3]}
        assert opaque <= pal | {oc}                                         # one palette
        seen.add(cell.tobytes())
    assert len(seen) == 8                                                   # 8 different views
    tags = atlas["meta"]["frameTags"]
    assert [t["from"] for t in tags] == list(range(8)) and tags[0]["direction"] == "forward"
    assert atlas["meta"]["pixelview"]["directions"] == 4
    assert [str(w.name) for w in written] == ["sheet.png", "sheet.json"]


def test_auto_palette_is_shared_by_the_whole_sheet_and_buffers_line_up(pipeline, tmp_path):
    pipeline.set_scene(primitive_scene())
    p = sprite_base().set("dither", palette="auto", auto_colors=6).set("output", buffers=True)
    sheet = sprites.render_sheet(pipeline, p, "prims", hex_path=tmp_path / "s.hex")
    sprites.write_sheet(sheet, tmp_path / "s.png", p, scale=2)
    pal = load_palette(tmp_path / "s.hex")
    assert len(pal) <= 6
    img = np.asarray(Image.open(tmp_path / "s.png").convert("RGBA"))
    codes = {tuple(c) for c in img[img[..., 3] == 255][:, :3]}
    oc = tuple(palette_codes(np.array([p.pixelate.outline_color]))[0])
    assert codes <= {tuple(c) for c in palette_codes(pal)} | {oc}
    depth = np.asarray(Image.open(tmp_path / "s.depth.png"))
    normal = np.asarray(Image.open(tmp_path / "s.normal.png"))
    ids = np.asarray(Image.open(tmp_path / "s.ids.png"))
    assert depth.dtype == np.uint16 and depth.shape == img.shape[:2] == ids.shape
    assert normal.shape == img.shape
    covered = depth > 0
    assert np.array_equal(covered, normal[..., 3] == 255)
    assert np.all(img[covered, 3] == 255)                 # geometry is opaque in the sheet
    assert set(np.unique(ids[covered])) <= {1, 2, 3, 4} and depth.max() == 65535
    n = normal[covered][:, :3] / 255.0 * 2 - 1
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=0.02)
    meta = json.loads((tmp_path / "s.json").read_text())["meta"]["pixelview"]
    assert meta["depth"]["near"] < meta["depth"]["far"] and len(meta["palette"]) == len(pal)


def test_sprites_command_batch_of_a_folder_with_progress(tmp_path, cube_obj, capsys):
    models = tmp_path / "models"
    models.mkdir()
    (models / "a.obj").write_text(cube_obj)
    (models / "b.obj").write_text(cube_obj.replace("v 1 1 1", "v 1.5 1.5 1.5"))
    (models / "notes.txt").write_text("not a model")
    rc = cli.main(["sprites", str(models), "-o", str(tmp_path / "out"), "--directions", "2",
                   "--size", "16", "--pixel-size", "2", "--buffers"])
    err = capsys.readouterr().err
    assert rc == 0 and "2/2" in err and "[" in err
    for stem in ("a", "b"):
        assert json.loads((tmp_path / "out" / f"{stem}.json").read_text())["frames"]
        assert Image.open(tmp_path / "out" / f"{stem}.png").size == (32, 16)
        assert (tmp_path / "out" / f"{stem}.depth.png").exists()


def test_render_command_writes_buffers_beside_the_image(tmp_path, cube_obj):
    (tmp_path / "c.obj").write_text(cube_obj)
    out = tmp_path / "c.png"
    rc = cli.main(["render", str(tmp_path / "c.obj"), "-o", str(out), "--size", "64x48",
                   "--buffers", "--scale", "2"])
    assert rc == 0
    img = Image.open(out)
    for k in ("depth", "normal", "ids"):
        b = Image.open(tmp_path / f"c.{k}.png")
        assert b.size == img.size == (128, 96)
    d = np.asarray(Image.open(tmp_path / "c.depth.png"))
    assert d.max() == 65535 and (d == 0).any()
    assert "near" in json.loads(Image.open(tmp_path / "c.depth.png").text["pixelview-depth"])


def test_bench_stability_dispatches_to_the_stability_module(tmp_path, capsys):
    rc = cli.main(["bench", "stability", "--size", "64x40", "--frames", "2"])
    out = capsys.readouterr().out
    assert rc == 0 and "| orthographic | pan | snap | block" in out


# -- the viewer ---------------------------------------------------------------------------------

def test_viewer_panel_exports_sprites_and_freezes_the_palette(headless_viewer, tmp_path):
    v = headless_viewer(size=(800, 600), open_default=True, screenshot_dir=str(tmp_path))
    v.core.apply(params=v.core.params.set("sprites", directions=2, sprite_size=16)
        .set("dither", auto_colors=5))
    v.frame(2)
    for key in ("export_sprites", "freeze_palette"):
        assert key in v.core.panel.rects
    x0, y0, x1, y1 = v.core.panel.rects["freeze_palette"]
    v.click(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    v.frame()
    pal = v.core.params.dither.palette
    assert pal.endswith(".hex") and len(load_palette(pal)) <= 5
    x0, y0, x1, y1 = v.core.panel.rects["export_sprites"]
    v.click(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    v.frame()
    assert v.core.error is None, v.core.error
    atlas = json.loads(open(v.core.last_sprites.replace(".png", ".json")).read())
    assert len(atlas["frames"]) == 2 and Image.open(v.core.last_sprites).size == (32, 16)


def test_viewer_shows_the_snapped_remainder_as_a_shift(headless_viewer):
    v = headless_viewer(size=(640, 400), open_default=True)
    v.core.apply(show_overlay=False)
    v.core.apply(message=None)
    v.core.apply(params=v.core.params.set("camera", projection="orthographic", snap=True)
        .set("dither", anchor="block"))
    v.frame(2)
    cam = v.core.frame.camera
    x, y, w, h = v.core.view_rect()
    top = v.size[1] - (y + h)
    a = v.pixels()[top:top + h, x:x + w].astype(int)
    d = cam.block_world / cam.scene_radius
    v.core.apply(params=v.core.params.set("camera", pan_x=0.5 * d))     # half a block right
    v.frame()
    assert v.core.frame.camera.lattice == (1, 0)                   # rounds half up
    b = v.pixels()[top:top + h, x:x + w].astype(int)
    P = v.core.params.pixelate.pixel_size
    # the image moved one block left (snap) and half a block back right (display): P/2 left
    assert v.core.frame.display_shift == pytest.approx((P / 2, 0.0))
    s = P // 2
    assert np.array_equal(b[:h - 130, P:w - P], a[:h - 130, P + s:w - P + s])
