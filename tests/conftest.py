"""Shared fixtures: one headless GPU per session (EGL, llvmpipe here), a forced OpenGL 3.3 one,
and a check that no test leaves a GL error behind."""

from __future__ import annotations

import pytest

from pixelview.gpu.context import GPU
from pixelview.pipeline import Pipeline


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
