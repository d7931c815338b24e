"""The command line as the tests drive it: ``python -m pixelview ...`` in a subprocess, the way a
user runs it (stdout and stderr captured as text, ``PIXELVIEW_DEBUG`` unset so errors stay one
line)."""

from __future__ import annotations

import os
import subprocess
import sys


def run_cli(*args, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run ``pixelview ARGS`` with this interpreter; ``timeout`` in seconds."""
    env = dict(os.environ)
    env.pop("PIXELVIEW_DEBUG", None)
    return subprocess.run([sys.executable, "-m", "pixelview", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env)
