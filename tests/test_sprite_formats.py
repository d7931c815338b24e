"""Sprite files for games and editors (issue 11; docs/sprites.md): .aseprite read back with an
independent reader, Godot SpriteFrames, GIF / APNG previews with exact colours, trim and pivot,
and the output-format refusals of every command that writes images."""

from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest
from PIL import Image

import ase_reader
from loader_util import MODELS
from pixelview.sprites import render as sprites
from pixelview.sprites.export.formats import write_formats
from pixelview.palettes import load_palette, palette_codes
from pixelview.params import ChainParams
from pixelview.scene.readers.load import load_scene


def truck_params(**sp):
    p = ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
    return p.set("sprites", **{"directions": 2, "sprite_size": 24, "frames": 3, **sp})


@pytest.fixture(scope="module")
def truck(pipeline):
    pipeline.set_scene(load_scene(MODELS / "CesiumMilkTruck.glb"))
    return pipeline


def sheet_files(truck, tmp_path, formats, p=None, trim=False, scale=1):
    p = p or truck_params().set("dither", palette="pico8")
    sheet = sprites.render_sheet(truck, p, "truck", hex_path=tmp_path / "t.hex")
    if trim:
        from pixelview.sprites.trim import trimmed
        sheet = trimmed(sheet)
    written = write_formats(sheet, tmp_path / "t.png", p, formats, scale=scale)
    return sheet, written, p


def png_frames(tmp_path, stem="t"):
    """(atlas, [untrimmed RGBA of each frame]) from the written PNG sheet and its JSON."""
    atlas = json.loads((tmp_path / f"{stem}.json").read_text())
    img = np.asarray(Image.open(tmp_path / f"{stem}.png").convert("RGBA"))
    out = []
    for fr in atlas["frames"].values():
        r, s, src = fr["frame"], fr["spriteSourceSize"], fr["sourceSize"]
        full = np.zeros((src["h"], src["w"], 4), np.uint8)
        full[s["y"]:s["y"] + s["h"], s["x"]:s["x"] + s["w"]] = \
            img[r["y"]:r["y"] + r["h"], r["x"]:r["x"] + r["w"]]
        out.append(full)
    return atlas, out


def visible(a):
    """RGBA with the colour of fully transparent pixels zeroed (an indexed image keeps no
    colour under alpha 0; nothing shows it)."""
    a = a.copy()
    a[a[..., 3] == 0] = 0
    return a


def test_aseprite_indexed_reads_back_frame_by_frame(truck, tmp_path):
    sheet_files(truck, tmp_path, ["png", "aseprite"])
    atlas, frames = png_frames(tmp_path)
    ase = ase_reader.read(tmp_path / "t.aseprite")
    assert ase["depth"] == 8 and (ase["width"], ase["height"]) == (24, 24)
    assert [lay["name"] for lay in ase["layers"]] == ["color"]
    pico = palette_codes(load_palette("pico8"))
    assert np.array_equal(ase["palette"][:len(pico), :3], pico)           # the palette first
    assert ase["palette"][ase["transparent"], 3] == 0
    assert len(ase["frames"]) == len(frames) == 6
    for i, (fr, want) in enumerate(zip(atlas["frames"].values(), frames)):
        assert np.array_equal(ase_reader.frame_rgba(ase, i, 0), visible(want)), i
        assert ase["frames"][i]["duration"] == fr["duration"]
    assert [(t["name"], t["from"], t["to"]) for t in ase["tags"]] == \
        [(t["name"], t["from"], t["to"]) for t in atlas["meta"]["frameTags"]]
    assert len(ase["tags"]) == 2 and all(t["direction"] == 0 for t in ase["tags"])
    assert len({f.tobytes() for f in frames}) > 2                           # real animation


def test_aseprite_layers_are_the_buffer_sheets_on_the_same_rectangles(truck, tmp_path):
    p = truck_params(frames=2).set("dither", palette="pico8").set("output", buffers=True)
    sheet_files(truck, tmp_path, ["png", "aseprite"], p=p, scale=2)
    atlas, frames = png_frames(tmp_path)
    ase = ase_reader.read(tmp_path / "t.aseprite")
    names = [lay["name"] for lay in ase["layers"]]
    # issue 20 added the line mask ('lines') after the ID buffer
    assert names == ["color", "normal", "depth", "ids", "lines"] and ase["depth"] == 32
    assert [lay["visible"] for lay in ase["layers"]] == [True, False, False, False, False]
    normal = np.asarray(Image.open(tmp_path / "t.normal.png"))
    depth = np.asarray(Image.open(tmp_path / "t.depth.png")).astype(np.uint16)
    ids = np.asarray(Image.open(tmp_path / "t.ids.png")).astype(np.uint16)
    lines = np.asarray(Image.open(tmp_path / "t.lines.png"))
    assert set(np.unique(lines)) <= {0, 128, 255} and lines.any()
    for i, fr in enumerate(atlas["frames"].values()):
        r = fr["frame"]
        sl = (slice(r["y"], r["y"] + r["h"]), slice(r["x"], r["x"] + r["w"]))
        assert np.array_equal(ase_reader.frame_rgba(ase, i, 0), frames[i])
        assert np.array_equal(ase_reader.frame_rgba(ase, i, 1), normal[sl])
        d = ase_reader.frame_rgba(ase, i, 2)
        assert np.array_equal(d[..., 0], (depth[sl] >> 8).astype(np.uint8))
        assert np.array_equal(d[..., 3] > 0, depth[sl] > 0)
        n = ase_reader.frame_rgba(ase, i, 3)
        assert np.array_equal(n[..., 0].astype(int) + 256 * n[..., 1].astype(int), ids[sl])
        ln = ase_reader.frame_rgba(ase, i, 4)
        assert np.array_equal(ln[..., 0], lines[sl]) and np.array_equal(ln[..., 3] > 0,
                                                                         lines[sl] > 0)
    assert ase["width"] == 48                                              # --scale 2


def parse_tres(text: str):
    """Sections of a Godot text resource: [(header, {key: raw value})]; values may span
    lines (the animations array)."""
    sections = []
    for block in re.split(r"\n(?=\[)", text.strip()):
        head, _, body = block.partition("\n")
        props = {}
        for m in re.finditer(r"^(\w+) = (.*?)(?=^\w+ = |\Z)", body, re.M | re.S):
            props[m.group(1)] = m.group(2).strip()
        sections.append((head, props))
    return sections


def test_godot4_spriteframes_regions_animations_and_canvas_texture(truck, tmp_path):
    p = truck_params().set("dither", palette="pico8").set("output", buffers=True)
    sheet_files(truck, tmp_path, ["godot", "godot3"], p=p)
    atlas = json.loads((tmp_path / "t.json").read_text())
    secs = parse_tres((tmp_path / "t.tres").read_text())
    head = secs[0][0]
    assert head.startswith('[gd_resource type="SpriteFrames"') and "format=3" in head
    assert f"load_steps={len(secs) - 1}" in head          # every resource + itself
    ext = {re.search(r'id="([^"]+)"', h).group(1): re.search(r'path="([^"]+)"', h).group(1)
           for h, _ in secs if h.startswith("[ext_resource")}
    assert sorted(ext.values()) == ["t.normal.png", "t.png"]
    assert all((tmp_path / v).is_file() for v in ext.values())
    canvas = [pr for h, pr in secs if 'type="CanvasTexture"' in h]
    assert len(canvas) == 1 and canvas[0]["normal_texture"] == 'ExtResource("2_normal")'
    regions = {re.search(r'id="([^"]+)"', h).group(1): pr["region"]
               for h, pr in secs if 'type="AtlasTexture"' in h}
    assert len(regions) == len(atlas["frames"])
    res = [pr for h, pr in secs if h == "[resource]"][0]
    anims = json.loads(re.sub(r'(SubResource|ExtResource)\("([^"]+)"\)', r'"\2"',
                              res["animations"].replace('&"', '"')))
    tags = atlas["meta"]["frameTags"]
    assert [a["name"] for a in anims] == [t["name"] for t in tags]
    frames = list(atlas["frames"].values())
    for a, t in zip(anims, tags):
        assert a["loop"] is True and len(a["frames"]) == t["to"] - t["from"] + 1
        for k, f in enumerate(a["frames"]):
            r = frames[t["from"] + k]["frame"]
            assert regions[f["texture"]] == f"Rect2({r['x']}, {r['y']}, {r['w']}, {r['h']})"
            seconds = f["duration"] / a["speed"]
            assert seconds == pytest.approx(frames[t["from"] + k]["duration"] / 1000, abs=1e-6)
    g3 = (tmp_path / "t.godot3.tres").read_text()
    assert "format=2" in g3 and g3.count('type="AtlasTexture"') == 2 * len(frames)
    assert g3.count('"name": "') == 2 * len(tags) and 'path="t.normal.png"' in g3


def gif_timeline(path):
    out = []
    with Image.open(path) as im:
        for k in range(im.n_frames):
            im.seek(k)
            out.append((np.asarray(im.convert("RGBA")).copy(), im.info["duration"]))
    return out


def merged(frames, ms):
    """Consecutive identical frames merged with their durations added (what the encoders
    store)."""
    out = []
    for f, d in zip(frames, ms):
        if out and np.array_equal(out[-1][0], f):
            out[-1][1] += d
        else:
            out.append([f, d])
    return out


@pytest.mark.parametrize("fmt", ["gif", "apng"])
def test_previews_one_per_tag_exact_colours_transparency_durations(truck, tmp_path, fmt):
    _, written, _ = sheet_files(truck, tmp_path, ["png", fmt])
    atlas, frames = png_frames(tmp_path)
    durs = [f["duration"] for f in atlas["frames"].values()]
    tags = atlas["meta"]["frameTags"]
    previews = [w for w in written if w.suffix == f".{fmt}"]
    assert len(previews) == len(tags)
    for t, path in zip(tags, previews):
        assert t["name"].replace(" ", "_") in path.name
        ms = durs[t["from"]:t["to"] + 1]
        want = merged(frames[t["from"]:t["to"] + 1], ms)
        got = gif_timeline(path)
        assert len(got) == len(want)
        # the running time at every frame's end: the atlas's ms (the clip's time to the ms),
        # a GIF's to the hundredth (within 5 ms of the clip: 5.5 of the atlas), an APNG's
        # delay fractions (within 0.5 ms of the atlas)
        tol = 5.5 if fmt == "gif" else 0.5
        assert np.allclose(np.cumsum([gd for _, gd in got]), np.cumsum([wd for _, wd in want]),
                           rtol=0, atol=tol + 1e-6)
        for (g, gd), (w, wd) in zip(got, want):
            assert np.array_equal(g[..., 3] > 0, w[..., 3] > 0)            # transparency
            assert np.array_equal(g[w[..., 3] > 0], w[w[..., 3] > 0])      # exact colours
        with Image.open(path) as im:
            assert im.info.get("loop") == 0
            if fmt == "gif":
                pal = np.array(im.getpalette()[:48]).reshape(-1, 3)
                assert np.array_equal(pal, palette_codes(load_palette("pico8")))


def test_gif_with_too_many_colours_is_refused_with_the_reason(tmp_path):
    from pixelview.errors import ParamError
    from pixelview.sprites.export.preview import write_gifs
    from pixelview.sprites.sheet import Frame, Sheet, Tag

    img = np.zeros((20, 20, 4), np.uint8)
    img[..., 0] = np.arange(400).reshape(20, 20) % 256
    img[..., 1] = np.arange(400).reshape(20, 20) // 256
    img[..., 3] = 255
    sheet = Sheet("many", {"color": img}, (Frame("f", (0, 0, 20, 20), (0, 0), (20, 20), 0.0,
                                                 0.1),), (Tag("t", 0, 0),))
    with pytest.raises(ParamError, match="400 colours.*apng"):
        write_gifs(sheet, tmp_path / "many")
    assert not list(tmp_path.iterdir())                   # nothing half-written
    # through the sprite writer: refused before the sheet's other formats are written
    from pixelview.sprites.export.json_atlas import from_json

    atlas = {"frames": {"f": {"frame": {"x": 0, "y": 0, "w": 20, "h": 20}, "duration": 100,
                              "spriteSourceSize": {"x": 0, "y": 0, "w": 20, "h": 20},
                              "sourceSize": {"w": 20, "h": 20}}},
             "meta": {"frameTags": [{"name": "t", "from": 0, "to": 0}], "size": {"w": 20,
                                                                                 "h": 20}}}
    with pytest.raises(ParamError, match="apng"):
        write_formats(from_json("s", img, atlas), tmp_path / "s.png", ChainParams(),
                      ["png", "aseprite", "gif"])
    assert not list(tmp_path.iterdir())


def test_trim_keeps_every_frame_and_its_place(truck, tmp_path):
    full, _, p = sheet_files(truck, tmp_path / "a", ["png"])
    _, frames_full = png_frames(tmp_path / "a")
    sheet_files(truck, tmp_path / "b", ["png", "aseprite"], trim=True)
    atlas, frames = png_frames(tmp_path / "b")
    assert all(np.array_equal(visible(a), visible(b)) for a, b in zip(frames, frames_full))
    fr = list(atlas["frames"].values())
    assert all(f["trimmed"] for f in fr) and {(f["sourceSize"]["w"], f["sourceSize"]["h"])
                                              for f in fr} == {(24, 24)}
    size = atlas["meta"]["size"]
    assert size["w"] * size["h"] < full.image.shape[0] * full.image.shape[1]
    ase = ase_reader.read(tmp_path / "b" / "t.aseprite")
    for i, f in enumerate(fr):
        x, y, _ = ase["frames"][i]["cels"][0]
        assert (x, y) == (f["spriteSourceSize"]["x"], f["spriteSourceSize"]["y"])
        assert np.array_equal(ase_reader.frame_rgba(ase, i, 0), visible(frames_full[i]))
    tres = parse_tres(write_godot(tmp_path / "b"))
    margins = [pr["margin"] for h, pr in tres if 'type="AtlasTexture"' in h]
    f0 = fr[0]
    assert margins[0] == (f"Rect2({f0['spriteSourceSize']['x']}, {f0['spriteSourceSize']['y']}, "
                          f"{24 - f0['frame']['w']}, {24 - f0['frame']['h']})")


def write_godot(folder):
    from pixelview.sprites.export import godot
    from pixelview.sprites.export.json_atlas import from_json

    atlas = json.loads((folder / "t.json").read_text())
    img = np.asarray(Image.open(folder / "t.png").convert("RGBA"))
    godot.write(from_json("t", img, atlas), folder / "t.tres", folder / "t.png")
    return (folder / "t.tres").read_text()


def test_pivot_is_the_projected_origin_and_fixed_through_a_clip(truck, tmp_path):
    sheet, _, p = sheet_files(truck, tmp_path, ["png"])
    atlas = json.loads((tmp_path / "t.json").read_text())
    fr = list(atlas["frames"].values())
    for t in atlas["meta"]["frameTags"]:
        pivots = {(fr[i]["pivot"]["x"], fr[i]["pivot"]["y"]) for i in range(t["from"],
                                                                          t["to"] + 1)}
        assert len(pivots) == 1                 # the camera holds still through a clip
    # the truck's origin is on the ground under it: below the sprite's centre, inside it
    px, py = fr[0]["pivot"]["x"], fr[0]["pivot"]["y"]
    assert 0.3 < px < 0.7 and 0.5 < py < 1.0
    # every frame's pivot is the origin through that frame's own camera (x right, y down)
    for cam, f in zip((f.view.camera for f in sheet.frames), fr):
        clip = cam.proj @ cam.view @ np.array([0.0, 0.0, 0.0, 1.0])
        ndc = clip[:2] / clip[3]
        assert (f["pivot"]["x"], f["pivot"]["y"]) == pytest.approx(
            ((ndc[0] + 1) / 2, (1 - ndc[1]) / 2), abs=1e-5)


def test_viewer_sprite_export_offers_the_same_formats(headless_viewer, tmp_path):
    from pixelview.sprites.export.formats import FORMATS

    v = headless_viewer(size=(800, 900), open_default=True, screenshot_dir=str(tmp_path))
    v.core.apply(params=v.core.params.set("sprites", directions=2, sprite_size=16)
        .set("dither", palette="pico8"))
    v.frame(2)
    for f in FORMATS:
        assert f"sprite_format_{f}" in v.core.panel.rects, f
    for key in ("sprite_format_png", "sprite_format_aseprite", "sprite_format_gif",
                "sprite_trim"):                   # png off; aseprite, gif, trim on
        x0, y0, x1, y1 = v.core.panel.rects[key]
        v.click(0.5 * (x0 + x1), 0.5 * (y0 + y1))
        v.frame()
    assert v.core.panel.sprite_formats == ["aseprite", "gif"] and v.core.panel.sprite_trim
    x0, y0, x1, y1 = v.core.panel.rects["export_sprites"]
    v.click(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    v.frame()
    assert v.core.error is None, v.core.error
    files = sorted(p.rsplit(".", 1)[-1] for p in v.core.last_sprite_files)
    assert files == ["aseprite", "gif", "gif"]
    ase = ase_reader.read(next(p for p in v.core.last_sprite_files if p.endswith(".aseprite")))
    assert len(ase["frames"]) == 2 and ase["depth"] == 8 and len(ase["tags"]) == 2


def test_a_clip_played_once_is_played_once_in_every_format(truck, tmp_path):
    p = truck_params(loop=False).set("dither", palette="pico8")
    _, written, _ = sheet_files(truck, tmp_path, ["aseprite", "godot", "gif", "apng"], p=p)
    atlas = json.loads((tmp_path / "t.json").read_text())
    assert {t["repeat"] for t in atlas["meta"]["frameTags"]} == {"1"}
    ase = ase_reader.read(tmp_path / "t.aseprite")
    assert {t["repeat"] for t in ase["tags"]} == {1}
    tres = (tmp_path / "t.tres").read_text()
    assert '"loop": false' in tres and '"loop": true' not in tres
    for w in written:
        if w.suffix in (".gif", ".apng"):
            with Image.open(w) as im:
                assert im.info.get("loop", 1) != 0, w.name     # not "forever"


GODOT3_SCRIPT = """extends SceneTree
func _init():
\tvar sf = load("res://t.godot3.tres")
\tvar out = []
\tfor a in sf.get_animation_names():
\t\tvar frames = []
\t\tfor i in range(sf.get_frame_count(a)):
\t\t\tvar t = sf.get_frame(a, i)
\t\t\tframes.append([t.region.position.x, t.region.position.y, t.region.size.x,
\t\t\t\tt.region.size.y, t.margin.position.x, t.margin.position.y, t.get_size().x,
\t\t\t\tt.get_size().y, t.atlas.resource_path])
\t\tout.append({"name": a, "speed": sf.get_animation_speed(a),
\t\t\t"loop": sf.get_animation_loop(a), "frames": frames})
\tprint("PIXELVIEW " + to_json(out))
\tquit()
"""


def test_godot3_resource_loads_in_a_real_headless_godot3(truck, tmp_path):
    """Debian's godot3-server, when installed (apt install godot3-server): the editor imports
    the sheet, then a script loads the SpriteFrames and prints what Godot read."""
    import shutil
    import subprocess

    godot = shutil.which("godot3-server")
    if godot is None:
        pytest.skip("godot3-server is not installed")
    proj = tmp_path / "proj"
    proj.mkdir()
    p = truck_params().set("dither", palette="pico8").set("output", buffers=True)
    sheet_files(truck, proj, ["godot3"], p=p, trim=True)
    (proj / "project.godot").write_text('config_version=4\n\n[application]\nconfig/name="t"\n')
    (proj / "load.gd").write_text(GODOT3_SCRIPT)
    env = dict(os.environ, HOME=str(tmp_path))         # Godot writes its settings there
    subprocess.run([godot, "--path", str(proj), "--editor", "--quit"], env=env,
                   capture_output=True, timeout=120, check=True)
    r = subprocess.run([godot, "--path", str(proj), "-s", "load.gd"], env=env,
                       capture_output=True, text=True, timeout=120)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("PIXELVIEW ")]
    assert line, r.stdout + r.stderr
    anims = json.loads(line[0][len("PIXELVIEW "):])
    atlas = json.loads((proj / "t.json").read_text())
    frames = list(atlas["frames"].values())
    tags = atlas["meta"]["frameTags"]
    names = [t["name"] for t in tags]
    assert sorted(a["name"] for a in anims) == sorted(names + [n + "_normal" for n in names])
    for a in anims:                    # NAME_normal: the same regions, in the normal sheet
        t = next(t for t in tags if a["name"] in (t["name"], t["name"] + "_normal"))
        assert a["loop"] is True and len(a["frames"]) == t["to"] - t["from"] + 1
        ms = [f["duration"] for f in frames[t["from"]:t["to"] + 1]]     # the loop is exact
        assert len(a["frames"]) / a["speed"] == pytest.approx(sum(ms) / 1000, rel=1e-5)
        for k, got in enumerate(a["frames"]):
            f = frames[t["from"] + k]
            r_, s_ = f["frame"], f["spriteSourceSize"]
            sheet = "res://t.normal.png" if a["name"].endswith("_normal") else "res://t.png"
            assert got == [r_["x"], r_["y"], r_["w"], r_["h"], s_["x"], s_["y"], 24, 24, sheet]
