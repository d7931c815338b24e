"""Window fixtures: an X display for the viewer tests (tests/xvfb.py)."""

from __future__ import annotations

import os
import subprocess

import pytest

import xvfb


def _display_works(display: str) -> bool:
    try:
        return subprocess.run(["xdotool", "getdisplaygeometry"], env=xvfb.env_for(display),
                              capture_output=True, timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


@pytest.fixture(scope="session")
def x_display():
    """DISPLAY if one is set and answers, else a private Xvfb started here (installed through
    scripts/setup-system when missing). Skips only when no Xvfb can be had."""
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
