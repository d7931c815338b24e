"""pixelview as a library (issue 21 item 3; docs/library.md), called as a user would: the same
pixels and files as the CLI, the schema's names and its ParamError messages, a Renderer that
owns its GL context, and two of them side by side in one process."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import pixelview
from loader_util import MODELS
from pixelview import cli
from pixelview.scene.objects import side_file

SPOT = MODELS / "spot.obj"
LUMBERJACK = MODELS / "animated" / "lumberjack" / "lumberjack.glb"


def test_import_pixelview_stays_light():
    code = ("import sys, pixelview; heavy = [m for m in ('numpy', 'moderngl', 'PIL', 'trimesh')"
            " if m in sys.modules]; print(heavy); pixelview.render; "
            "print('moderngl' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split("\n")
    assert out[0] == "[]" and out[1] == "True"        # the API comes in on first use


def test_render_gives_the_pixels_the_cli_writes(tmp_path):
    img = pixelview.render(SPOT, size=(96, 64), pixel_size=2, palette="pico8", yaw=60.0)
    assert img.shape == (64, 96, 4) and img.dtype == np.uint8
    rc = cli.main(["render", str(SPOT), "-o", str(tmp_path / "s.png"), "--size", "96x64",
                   "--pixel-size", "2", "--palette", "pico8", "--yaw", "60"])
    assert rc == 0
    png = np.asarray(Image.open(tmp_path / "s.png").convert("RGB"))
    assert np.array_equal(img[..., :3], png)
    assert len({tuple(c) for c in img.reshape(-1, 4)}) > 3          # a picture, not a fill
    # the written PNG's parameters as a preset: the same image again
    assert np.array_equal(pixelview.render(SPOT, preset=tmp_path / "s.png"), img)


@pytest.mark.parametrize("kw,flags", [
    ({"pixel_size": 0}, ["--pixel-size", "0"]),
    ({"toon_bands": 1}, ["--toon-bands", "1"]),
    ({"blur_size": 4}, ["--blur-size", "4"]),
    ({"edge": {"sigma": 1e9}}, ["--sigma", "1e9"]),
    ({"size": "0x10"}, ["--size", "0x10"]),
])
def test_a_bad_parameter_raises_the_message_the_cli_prints(tmp_path, capsys, kw, flags):
    with pytest.raises(pixelview.ParamError) as e:
        pixelview.render(SPOT, **kw)
    rc = cli.main(["render", str(SPOT), "-o", str(tmp_path / "s.png")] + flags)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc != 0 and err[-1].startswith("pixelview: error: ")
    assert str(e.value) == err[-1][len("pixelview: error: "):]
    assert not (tmp_path / "s.png").exists()


def test_the_schema_names_three_ways_and_their_refusals():
    a = pixelview.parameters(pixel_size=3, palette="pico8", size=(40, 30))
    b = pixelview.parameters(**{"pixelate.pixel_size": 3, "dither.palette": "pico8",
                                "output.size": "40x30"})
    c = pixelview.parameters(pixelate={"pixel_size": 3}, dither={"palette": "pico8"},
                             output={"size": [40, 30]})
    assert a == b == c and a.pixelate.pixel_size == 3 and a.output.size == (40, 30)
    with pytest.raises(pixelview.ParamError, match="several groups: write pixelate.mode or "
                                                   "dither.mode"):
        pixelview.parameters(mode="none")
    with pytest.raises(pixelview.ParamError, match="did you mean 'pixel_size'"):
        pixelview.parameters(pixelsize=3)
    with pytest.raises(pixelview.ParamError, match="pixelate.pixel_size must be an integer"):
        pixelview.parameters(pixel_size="3")
    with pytest.raises(pixelview.ParamError, match="dither.mode must be one of"):
        pixelview.parameters(**{"dither.mode": "wobble"})
    with pytest.raises(pixelview.ParamError, match="unknown parameter group 'dithr'"):
        pixelview.parameters(**{"dithr.mode": "none"})
    o = pixelview.parameters(objects={"geometry": {"outline": False, "toon_bands": 3}})
    assert o.object("geometry").outline is False and o.object("geometry").toon_bands == 3
    with pytest.raises(pixelview.ParamError, match="objects.geometry: .*toon_bands"):
        pixelview.parameters(objects={"geometry": {"toon_bands": 1}})


def test_sprite_sheet_is_the_sheet_and_the_files_of_the_cli(tmp_path):
    kw = dict(directions=2, sprite_size=24, pixel_size=2, clips="Walk", fps=12.0,
              palette="pico8")
    with pytest.raises(pixelview.ParamError, match="the output folder does not exist"):
        pixelview.sprite_sheet(LUMBERJACK, tmp_path / "a" / "lj.png", **kw)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    sheet = pixelview.sprite_sheet(LUMBERJACK, tmp_path / "a" / "lj.png",
                                   formats=["png", "aseprite", "gif"], trim=True, **kw)
    assert isinstance(sheet, pixelview.Sheet) and len(sheet.tags) == 2
    assert [f.duration_ms for f in sheet.frames[:3]] == [83, 84, 83]
    assert all(f.trimmed for f in sheet.frames)
    rc = cli.main(["sprites", str(LUMBERJACK), "-o", str(tmp_path / "b" / "lj.png"),
                   "--directions", "2", "--size", "24", "--pixel-size", "2", "--clips", "Walk",
                   "--fps", "12", "--palette", "pico8", "--trim",
                   "--format", "png", "aseprite", "gif"])
    assert rc == 0
    files = sorted(p.name for p in (tmp_path / "b").iterdir())
    assert files == sorted(p.name for p in (tmp_path / "a").iterdir()) and len(files) == 5
    for name in files:                                  # byte for byte
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    # and without a file: the same sheet, written later by write_sheet
    again = pixelview.sprite_sheet(LUMBERJACK, trim=True, **kw)
    assert np.array_equal(again.image, sheet.image) and again.frames == sheet.frames
    pixelview.write_sheet(again, tmp_path / "c.png", formats=["png"])
    atlas = json.loads((tmp_path / "c.json").read_text())
    assert atlas == json.loads((tmp_path / "a" / "lj.json").read_text()) | \
        {"meta": {**atlas["meta"], "image": "c.png"}}
    with pytest.raises(pixelview.ParamError, match="sprite_size"):
        pixelview.sprite_sheet(LUMBERJACK, size=(64, 64))


def test_two_renderers_live_side_by_side_and_each_owns_its_context():
    one = pixelview.render(SPOT, size=(64, 48), pixel_size=2, palette="gameboy")
    two = pixelview.render(SPOT, size=(80, 40), pixel_size=4, dither={"mode": "none"}, yaw=200.0)
    with pixelview.Renderer() as r1, pixelview.Renderer(gl_version=330) as r2:
        assert r1.gpu.ctx is not r2.gpu.ctx
        a = r1.render(SPOT, size=(64, 48), pixel_size=2, palette="gameboy")
        b = r2.render(SPOT, size=(80, 40), pixel_size=4, dither={"mode": "none"}, yaw=200.0)
        a2 = r1.render(SPOT, size=(64, 48), pixel_size=2, palette="gameboy")
        sheet = r2.sprite_sheet(SPOT, directions=2, sprite_size=16, pixel_size=2)
        r2.close()
        a3 = r1.render(SPOT, size=(64, 48), pixel_size=2, palette="gameboy")
        with pytest.raises(pixelview.PixelviewError, match="closed"):
            r2.render(SPOT)
    for x in (a, a2, a3):
        assert np.array_equal(x, one)
    assert np.array_equal(b, two) and not np.array_equal(one[:40, :64], two[:40, :64])
    assert sheet.image.shape == (16, 32, 4)
    assert r1.gpu._released and r2.gpu._released
    with pytest.raises(pixelview.PixelviewError, match="closed"):
        r1.render(SPOT)


def test_a_models_warnings_are_python_warnings(tmp_path, cube_obj):
    m = tmp_path / "box.obj"
    m.write_text(cube_obj)
    side_file(m).write_text(json.dumps({"box": {"outline": False}}))
    with pytest.warns(pixelview.PixelviewWarning, match="no object or material named 'box'.*"
                                                        "objects 'geometry'"):
        pixelview.render(m, size=(32, 32))
    said = []
    with pixelview.Renderer(warn=said.append) as r:
        r.render(m, size=(32, 32))
    assert len(said) == 1 and said[0].startswith("box.obj: box.obj.pixelview.json: ")
    with pytest.raises(pixelview.LoadError, match="nothing.obj"):
        pixelview.render(tmp_path / "nothing.obj")
