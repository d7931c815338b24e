"""The command line end to end (f3d's rule: the CLI is the harness). Real processes: a render,
a stylize, --dump-stages, presets, and every kind of bad input ending in one line on stderr and
a non-zero exit, never a traceback."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from loader_util import MODELS  # noqa: E402
from pixelview.testing.cli import run_cli


def run(*args, timeout=120):
    return run_cli(*args, timeout=timeout)


def assert_clean_failure(r, *words):
    assert r.returncode != 0, r.stdout + r.stderr
    lines = [ln for ln in r.stderr.strip().splitlines() if not ln.startswith("pixelview: warning")]
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("pixelview: error: "), r.stderr
    assert "Traceback" not in r.stderr
    for w in words:
        assert w.lower() in lines[0].lower(), (w, lines[0])


def test_render_writes_the_png_with_parameters(tmp_path):
    out = tmp_path / "out.png"
    r = run("render", MODELS / "BoxTextured-glTF" / "BoxTextured.gltf", "-o", out,
            "--size", "160x100", "--pixel-size", "3", "--palette", "gameboy", "--scale", "2")
    assert r.returncode == 0, r.stderr
    with Image.open(out) as im:
        assert im.size == (320, 200)
        meta = json.loads(im.text["pixelview"])
        pix = np.asarray(im.convert("RGB"))
    assert meta["pixelate"]["pixel_size"] == 3 and meta["dither"]["palette"] == "gameboy"
    assert meta["output"]["size"] == [160, 100]
    # Game Boy: four greens and the outline colour only
    assert len(np.unique(pix.reshape(-1, 3), axis=0)) <= 6


def test_dump_stages_writes_every_stage(tmp_path):
    d = tmp_path / "stages"
    r = run("render", MODELS / "CesiumMilkTruck.glb", "-o", tmp_path / "t.png", "--size",
            "120x80", "--dump-stages", d, "--timing")
    assert r.returncode == 0, r.stderr
    assert "CPU wall time around ctx.finish()" in r.stdout
    for name in ("lit", "depth", "normal", "gray", "blur", "gx", "gy", "magnitude", "nms",
                 "edges", "subpixel", "pixelated", "dithered", "final"):
        a = np.load(d / f"{name}.npy")
        assert a.dtype == np.float32 and np.isfinite(a).all(), name
        assert (d / f"{name}.png").is_file()
    assert np.load(d / "subpixel.npy").shape == (80, 120, 2)
    assert set(np.unique(np.load(d / "edges.npy"))) <= {0.0, 1.0}


def test_stylize_and_preset_round_trip(tmp_path):
    src = MODELS / "fuze" / "fuze uv.jpg"
    a = tmp_path / "a.png"
    r = run("stylize", src, "-o", a, "--pixel-size", "8", "--levels", "3")
    assert r.returncode == 0, r.stderr
    b = tmp_path / "b.png"
    r = run("stylize", src, "-o", b, "--preset", a)     # the parameters inside a's PNG
    assert r.returncode == 0, r.stderr
    assert np.array_equal(np.asarray(Image.open(a)), np.asarray(Image.open(b)))


BAD_MODELS = [
    ("validator/empty_file.glb", "empty"),
    ("validator/invalid_magic.glb", "magic"),
    ("validator/truncated_chunk_data.glb", ""),
    ("MissingBin/BoxTextured.gltf", "BoxTextured0.bin"),
    ("gltf1/box-textured-binary.glb", "1.0"),
    ("BoxMeshopt.glb", "EXT_meshopt_compression"),
    ("CesiumBalloonKTX2.glb", "KHR_texture_basisu"),
    ("BoxWithInfinites.glb", ""),
    ("no/such/file.glb", "not found"),
]


@pytest.mark.parametrize("rel,word", BAD_MODELS, ids=[b[0] for b in BAD_MODELS])
def test_bad_model_one_line_nonzero_no_traceback(tmp_path, rel, word):
    out = tmp_path / "out.png"
    r = run("render", MODELS / rel, "-o", out, "--size", "64x48")
    assert_clean_failure(r, word, Path(rel).name)
    assert not out.exists()                             # nothing half-written


@pytest.mark.parametrize("args,word", [
    (["--pixel-size", "0"], "pixel_size"),
    (["--size", "0x10"], "size"),
    (["--blur-size", "4"], "odd"),
    (["--palette", "no-such-palette"], "palette"),
    (["--sigma", "nan"], "finite"),
    (["--no-such-option"], "unrecognized"),
    (["--edges", "geometry"], "geometry"),
])
def test_bad_parameters_one_line(tmp_path, args, word):
    r = run("stylize", MODELS / "fuze" / "fuze uv.jpg", "-o", tmp_path / "x.png", *args)
    assert_clean_failure(r, word)


def test_bad_image_and_unwritable_output(tmp_path):
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"\x89PNG\r\n\x1a\n" + os.urandom(200))
    assert_clean_failure(run("stylize", junk, "-o", tmp_path / "x.png"), "junk.png")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = run("stylize", MODELS / "fuze" / "fuze uv.jpg", "-o", blocker / "x.png")
    assert_clean_failure(r)


def test_warnings_are_one_line_each_and_the_render_succeeds(tmp_path):
    r = run("render", MODELS / "mat_test" / "mat_test.obj", "-o", tmp_path / "m.png",
            "--size", "64x48")
    assert r.returncode == 0, r.stderr
    warns = [ln for ln in r.stderr.splitlines() if ln.startswith("pixelview: warning: ")]
    assert any("black.png" in w for w in warns), r.stderr


def test_version_prints_the_package_version():
    import pixelview

    r = run("--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"pixelview {pixelview.__version__}"
