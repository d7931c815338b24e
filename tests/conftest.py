"""Shared fixtures: one headless GPU per session (EGL, llvmpipe here), a forced OpenGL 3.3 one,
a check that no test leaves a GL error behind, and the window fixtures of the viewer tests
(an X display, pixelview/testing/xvfb.py)."""

from __future__ import annotations

import os
import subprocess

import pytest

from pixelview.gpu.context import GPU
from pixelview.chain.pipeline import Pipeline
from pixelview.testing.headless_viewer import HeadlessViewer
try:
    from . import xvfb  # tests/ as a package
except ImportError:
    import xvfb

#: --fail-on-skip and the skip allow list (tests/skip_allowlist.txt), used by .ci/run
pytest_plugins = ["pixelview.testing.skipgate"]

CUBE_OBJ = "\n".join([
    "v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0", "v 0 0 1", "v 1 0 1", "v 1 1 1", "v 0 1 1",
    "f 1 3 2", "f 1 4 3", "f 5 6 7", "f 5 7 8", "f 1 2 6", "f 1 6 5", "f 2 3 7", "f 2 7 6",
    "f 3 4 8", "f 3 8 7", "f 4 1 5", "f 4 5 8"]) + "\n"


@pytest.fixture(scope="session")
def cube_obj() -> str:
    """The text of a 12-triangle OBJ cube."""
    return CUBE_OBJ


def _display_works(display: str) -> bool:
    try:
        return subprocess.run(["xdotool", "getdisplaygeometry"], env=xvfb.env_for(display),
                              capture_output=True, timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@pytest.fixture(scope="session")
def x_display():
    """DISPLAY if one is set and answers, else a private Xvfb started here (the X tools come
    from scripts/setup-system, which make and CI run). Skips only when no Xvfb can be had."""
    if os.environ.get("DISPLAY") and _display_works(os.environ["DISPLAY"]):
        yield os.environ["DISPLAY"]
        return
    try:
        server = xvfb.Xvfb()
    except xvfb.NoDisplay as e:
        pytest.skip(str(e))
    try:
        yield server.display
    finally:
        server.stop()


@pytest.fixture
def headless_viewer():
    made = []

    def make(**kw):
        v = HeadlessViewer(**kw)
        made.append(v)
        return v

    yield make
    for v in made:
        v.release()



@pytest.fixture(scope="session")
def gpu():
    g = GPU.headless()
    yield g
    g.release()


@pytest.fixture(scope="session")
def gpu33():
    """The OpenGL 3.3 core path (no compute shaders, GLSL 330), as on macOS."""
    g = GPU.headless(max_version=330)
    yield g
    g.release()


@pytest.fixture(scope="session")
def pipeline(gpu):
    p = Pipeline(gpu)
    yield p
    p.release()


@pytest.fixture(scope="session")
def pipeline33(gpu33):
    p = Pipeline(gpu33)
    yield p
    p.release()


@pytest.fixture(autouse=True)
def _no_gl_error(request):
    """Every test that used a GPU leaves no GL error behind (moderngl's conftest does this)."""
    yield
    for name in ("gpu", "gpu33"):
        if name in request.fixturenames:
            g = request.getfixturevalue(name)
            with g.activate():
                assert g.ctx.error == "GL_NO_ERROR", f"GL error after {request.node.name}"
