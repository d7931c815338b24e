"""Exact frame timing in every file (issue 22 item 2; docs/sprites.md, "Frame timing"): each
file's durations, read back from the written file, add up to the clip's real time at every
frame, in the file's own unit; and the sheet model's trim and scale are functions that leave
the sheet they are given as it was (issue 25 item 3)."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from PIL import Image

import ase_reader
from loader_util import MODELS
from pixelview.sprites import render as sprites
from pixelview.sprites.export.formats import write_formats
from pixelview.sprites.export.preview import delay_fraction
from pixelview.sprites.sheet import Frame, scaled, ticks
from pixelview.sprites.trim import trimmed
from pixelview.params import ChainParams
from pixelview.scene.readers.load import load_scene
from test_sprite_formats import parse_tres, visible

LUMBERJACK = MODELS / "animated" / "lumberjack" / "lumberjack.glb"
FPS = 12.0


def test_durations_are_differences_of_the_rounded_running_time():
    frames = [Frame("f", (0, 0, 1, 1), (0, 0), (1, 1), k / FPS, (k + 1) / FPS)
              for k in range(40)]
    ms = [f.duration_ms for f in frames]
    assert ms[:6] == [83, 84, 83, 83, 84, 83]
    assert sum(ms) == 3333                              # 40 frames at 12 fps: 3.333 s
    for k in range(41):                                 # the running sum at every frame
        assert abs(sum(ms[:k]) - 1000 * k / FPS) <= 0.5
    cs = [f.duration(100) for f in frames]
    assert cs[:3] == [8, 9, 8] and sum(cs) == 333
    assert ticks(0.0125, 100) == 1 and ticks(0.0124, 100) == 1 and ticks(0.0049, 100) == 0


@pytest.mark.parametrize("seconds", [1 / 12, 0.125, 1.6666666269302368, 0.0416666, 7.3, 900.0])
def test_an_apng_delay_is_the_nearest_16_bit_fraction(seconds):
    num, den = delay_fraction(seconds)
    assert 1 <= num <= 65535 and 1 <= den <= 65535
    assert abs(num / den - seconds) <= 1e-4 * seconds
    if seconds == 1 / 12:
        assert (num, den) == (1, 12)                    # exact where it can be


@pytest.fixture(scope="module")
def walk_files(pipeline, tmp_path_factory):
    scene = load_scene(LUMBERJACK)
    walk = next(a for a in scene.animations if a.name == "Walk")
    pipeline.set_scene(scene)
    p = (ChainParams().set("pixelate", pixel_size=2).apply(sprites.SPRITE_DEFAULTS)
         .set("sprites", directions=1, sprite_size=32, clips="Walk", fps=FPS)
         .set("dither", palette="pico8"))
    sheet = sprites.render_sheet(pipeline, p, "lj")
    out = tmp_path_factory.mktemp("timing")
    written = write_formats(sheet, out / "lj.png", p,
                            ["png", "aseprite", "godot", "godot3", "gif", "apng"])
    n = int(round(walk.duration * FPS))
    # the clip's real time at each frame's end: k / fps, the last at the clip's end
    ends = np.append(np.arange(1, n) / FPS, walk.duration) * 1000.0
    return out, written, ends


def assert_runs(durations_ms, ends_ms, tol):
    got = np.cumsum(np.asarray(durations_ms, np.float64))
    assert len(got) == len(ends_ms)
    err = np.abs(got - ends_ms)
    assert err.max() <= tol + 1e-6, (list(durations_ms), err.max())


def test_the_atlas_and_aseprite_durations_add_up_to_the_clip_at_every_frame(walk_files):
    out, _, ends = walk_files
    atlas = json.loads((out / "lj.json").read_text())
    ms = [f["duration"] for f in atlas["frames"].values()]
    assert_runs(ms, ends, 0.5)
    assert set(ms[:-1]) == {83, 84}                     # not 83 throughout (drift)
    ase = ase_reader.read(out / "lj.aseprite")
    assert_runs([f["duration"] for f in ase["frames"]], ends, 0.5)


def test_godot_speed_and_frame_durations_add_up_to_the_clip(walk_files):
    out, _, ends = walk_files
    secs = parse_tres((out / "lj.tres").read_text())
    res = [pr for h, pr in secs if h == "[resource]"][0]
    anims = json.loads(re.sub(r'(SubResource|ExtResource)\("([^"]+)"\)', r'"\2"',
                              res["animations"].replace('&"', '"')))
    assert len(anims) == 1
    a = anims[0]
    assert_runs([1000.0 * f["duration"] / a["speed"] for f in a["frames"]], ends, 0.5 + 1e-3)
    # Godot 3 has one frame rate per animation: the whole loop is exact
    g3 = (out / "lj.godot3.tres").read_text()
    speed = float(re.search(r'"speed": ([0-9.]+)', g3).group(1))
    refs = re.search(r'"frames": \[ (.*?) \]', g3).group(1).count("SubResource")
    assert 1000.0 * refs / speed == pytest.approx(ends[-1], abs=0.5)


def previews(written, ext):
    files = [w for w in written if w.suffix == ext]
    assert len(files) == 1
    with Image.open(files[0]) as im:
        return [im.seek(k) or im.info["duration"] for k in range(im.n_frames)]


def test_gif_centiseconds_add_up_to_the_clip_at_every_frame(walk_files):
    _, written, ends = walk_files
    ms = previews(written, ".gif")
    assert all(d % 10 == 0 for d in ms)                 # whole hundredths
    assert_runs(ms, ends, 5.0)
    assert {8, 9} <= {d // 10 for d in ms}


def test_apng_delay_fractions_are_the_clip_time(walk_files):
    _, written, ends = walk_files
    ms = previews(written, ".apng")
    assert_runs(ms, ends, 1e-3)
    assert all(abs(d * FPS - 1000.0) < 1e-9 for d in ms[:-1])      # 1/12 s exactly


def test_trim_and_scale_are_functions_from_sheet_to_sheet(walk_files):
    out, _, _ = walk_files
    from pixelview.sprites.export.json_atlas import from_json

    image = np.asarray(Image.open(out / "lj.png").convert("RGBA"))
    sheet = from_json("lj", image, json.loads((out / "lj.json").read_text()))
    before = sheet.image.copy(), sheet.frames
    t = trimmed(sheet)
    s = scaled(t, 3)
    assert np.array_equal(sheet.image, before[0]) and sheet.frames == before[1]
    assert t.image.size < sheet.image.size and s.image.shape[:2] == tuple(3 * v for v in
                                                                        t.image.shape[:2])
    for i, (a, b) in enumerate(zip(t.frames, s.frames)):
        assert b.rect == tuple(3 * v for v in a.rect) and b.source == (96, 96)
        assert (a.start, a.end, a.pivot) == (b.start, b.end, b.pivot)
        assert np.array_equal(np.repeat(np.repeat(t.frame_image(i), 3, 0), 3, 1),
                              s.frame_image(i))
        assert np.array_equal(visible(t.frame_image(i)), visible(sheet.frame_image(i)))
