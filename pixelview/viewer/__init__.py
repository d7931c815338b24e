"""The interactive viewer (``pixelview [MODEL]``): a moderngl-window window on pyglet, Dear ImGui
through our own renderer, the parameter panel generated from ``pixelview.params``.

Importing this package loads no window toolkit; ``run_viewer`` does.
"""

from __future__ import annotations

from .options import open_window, parse_options
from .state import ViewerOptions


def run_viewer(argv_or_options=None, backend=None) -> int:
    """Open the viewer with ``ViewerOptions`` or a command line (None: ``sys.argv``); see
    ``pixelview.viewer.app.run_viewer``."""
    options = argv_or_options if isinstance(argv_or_options, ViewerOptions) else \
        parse_options(argv_or_options)
    return open_window(options, backend=backend)


__all__ = ["run_viewer"]
