"""Output files (issue 14 item 3, issue 11 item 6; docs/sprites.md "Output formats"): the
format follows the extension, .jpg only when asked, an extension we cannot write is a one-line
error before anything renders, and nothing half-written is left. One test per command that
writes images (render, stylize, sprites), real processes."""

from __future__ import annotations

import os

import numpy as np
import pytest
from PIL import Image

from loader_util import MODELS
from pixelview.testing.cli import run_cli

IMAGE = MODELS / "fuze" / "fuze uv.jpg"


def run(*args, timeout=120):
    return run_cli(*args, timeout=timeout)


def one_line_error(r, *words):
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("pixelview: error: "), r.stderr
    for w in words:
        assert w.lower() in lines[0].lower(), (w, lines[0])


def no_files(folder):
    return [p.name for p in folder.iterdir()]


@pytest.fixture
def cube(tmp_path, cube_obj):
    p = tmp_path / "in" / "cube.obj"
    p.parent.mkdir()
    p.write_text(cube_obj)
    return p


def test_render_format_by_extension(tmp_path, cube):
    out = tmp_path / "out"
    out.mkdir()
    common = ["--size", "64x48", "--pixel-size", "2", "--palette", "pico8"]
    r = run("render", cube, "-o", out / "a.png", *common)
    assert r.returncode == 0, r.stderr
    r = run("render", cube, "-o", out / "a.webp", *common)
    assert r.returncode == 0, r.stderr
    assert (out / "a.webp").read_bytes()[8:12] == b"WEBP"
    png = np.asarray(Image.open(out / "a.png").convert("RGB"))
    assert np.array_equal(np.asarray(Image.open(out / "a.webp").convert("RGB")), png)  # lossless
    r = run("render", cube, "-o", out / "a.jpg", *common)
    one_line_error(r, "a.jpg", "refusing JPEG", "smears pixel art", "--lossy")
    r = run("render", cube, "-o", out / "a.xyz", *common)
    one_line_error(r, "a.xyz", "cannot write", ".png", ".webp")
    assert sorted(no_files(out)) == ["a.png", "a.webp"]                 # nothing else
    r = run("render", cube, "-o", out / "a.jpg", "--lossy", *common)
    assert r.returncode == 0 and (out / "a.jpg").read_bytes()[:2] == b"\xff\xd8", r.stderr
    r = run("render", cube, "-o", tmp_path / "no" / "such" / "a.png", *common)
    one_line_error(r, "does not exist")
    if os.path.isdir("/proc"):          # unwritable even for root: refused before rendering
        one_line_error(run("render", cube, "-o", "/proc/a.png", *common), "/proc",
                       "not writable")


def test_stylize_format_by_extension(tmp_path):
    r = run("stylize", IMAGE, "-o", tmp_path / "s.jpeg", "--pixel-size", "8")
    one_line_error(r, "s.jpeg", "smears pixel art")
    r = run("stylize", IMAGE, "-o", tmp_path / "s.bmp", "--pixel-size", "8")
    one_line_error(r, "s.bmp", "cannot write")
    r = run("stylize", IMAGE, "-o", tmp_path / "s", "--pixel-size", "8")
    one_line_error(r, "no extension")
    assert no_files(tmp_path) == []
    r = run("stylize", IMAGE, "-o", tmp_path / "s.webp", "--pixel-size", "8")
    assert r.returncode == 0 and Image.open(tmp_path / "s.webp").format == "WEBP", r.stderr


def test_sprites_outputs_formats_and_batch_names(tmp_path, cube):
    out = tmp_path / "out"
    out.mkdir()
    small = ["--directions", "2", "--size", "12", "--pixel-size", "2"]
    one_line_error(run("sprites", cube, "-o", out / "s.jpg", *small), "smears pixel art")
    one_line_error(run("sprites", cube, "-o", out / "s.tga", *small), "cannot write")
    one_line_error(run("sprites", cube, "-o", out / "s.png", "--format", "png", "psd", *small),
                   "unknown sprite format 'psd'", "aseprite")
    one_line_error(run("sprites", cube, "-o", tmp_path / "missing" / "s.png", *small),
                   "does not exist")
    one_line_error(run("sprites", tmp_path / "nope.obj", "-o", out / "s.png", *small),
                   "nope.obj", "not found")
    assert no_files(out) == []
    (cube.parent / "cube.ply").write_bytes(b"ply\n")
    r = run("sprites", cube.parent, "-o", out / "sheets", *small)
    one_line_error(r, "cube.obj", "cube.ply", "both write")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    (cube.parent / "cube.ply").unlink()
    one_line_error(run("sprites", cube.parent, "-o", blocker / "sheets", *small),
                   "not a folder")
    if os.path.isdir("/proc"):
        one_line_error(run("sprites", cube.parent, "-o", "/proc/sheets", *small),
                       "/proc/sheets", "not writable")
    os.chmod(out, 0o500)
    try:
        if not os.access(out, os.W_OK):                # root writes anywhere: skip that part
            one_line_error(run("sprites", cube, "-o", out / "s.png", *small), "not writable")
    finally:
        os.chmod(out, 0o700)
    r = run("sprites", cube, "-o", out / "s.webp", "--format", "png", "aseprite", *small)
    assert r.returncode == 0, r.stderr
    assert sorted(no_files(out)) == ["s.aseprite", "s.json", "s.webp"]
