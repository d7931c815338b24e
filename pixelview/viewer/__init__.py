"""The interactive viewer (``pixelview [MODEL]``): a moderngl-window window on pyglet, Dear ImGui
through our own renderer, the parameter panel generated from ``pixelview.params``.

Importing this package loads no window toolkit; ``run_viewer`` does.
"""

from __future__ import annotations


def run_viewer(argv_or_options=None, backend=None) -> int:
    """Open the viewer; see ``pixelview.viewer.app.run_viewer``."""
    from .app import run_viewer as _run

    return _run(argv_or_options, backend=backend)


__all__ = ["run_viewer"]
