"""A machine where no OpenGL context can be made (issue 14, no OpenGL): every command ends in one
line that says what is missing and which Debian packages bring it, exit status 2, no traceback.

The real context creation is made to fail, nothing of ours is mocked: libglvnd is pointed at an
EGL vendor file that does not exist (as on a machine without Mesa's EGL, libegl-mesa0: EGL then
finds no device), Mesa's driver folder at an empty path, and DISPLAY at a display no server
serves (so neither the X11/GLX fallback of the headless context nor the viewer's window can
connect).
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

NO_GL = {"__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/pixelview/egl_vendor.json",
         "LIBGL_DRIVERS_PATH": "/nonexistent/pixelview/dri",
         "DISPLAY": ":59173", "XAUTHORITY": "/nonexistent/pixelview/Xauthority"}


def run_without_gl(tmp_path, *args):
    env = dict(os.environ, **NO_GL)
    env.pop("PIXELVIEW_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "pixelview", *map(str, args)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=180, env=env)


@pytest.mark.parametrize("command", ["render", "sprites", "bench", "bench-stability", "view"])
def test_every_command_says_what_is_missing(tmp_path, cube_obj, command):
    model = tmp_path / "cube.obj"
    model.write_text(cube_obj)
    args = {"render": ["render", model, "-o", tmp_path / "o.png"],
            "sprites": ["sprites", model, "-o", tmp_path / "s.png"],
            "bench": ["bench", "--quick", "--out", tmp_path / "bench"],
            "bench-stability": ["bench", "stability", "--output", tmp_path / "stab.md"],
            "view": [model]}[command]
    r = run_without_gl(tmp_path, *args)
    assert r.returncode == 2, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
    lines = r.stderr.strip().splitlines()
    assert "Traceback" not in r.stderr
    assert len(lines) == 1, r.stderr
    line = lines[0]
    assert line.startswith("pixelview: error: no "), line
    assert "Debian:" in line, line
    if command == "view":
        assert "no display for the viewer window" in line and "xvfb" in line, line
    else:
        assert "no OpenGL 3.3 context could be made" in line, line
        assert "libegl1 libegl-mesa0 libgl1-mesa-dri" in line, line
        assert "EGL:" in line and "X11/GLX:" in line, line     # both ways were tried
