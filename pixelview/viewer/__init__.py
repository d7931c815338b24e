"""The interactive viewer (``pixelview [MODEL]``): a moderngl-window window on pyglet, Dear ImGui
through our own renderer, the parameter panel generated from ``pixelview.params``.

Importing this package loads no window toolkit; ``run_viewer`` does.
"""

from __future__ import annotations

from .options import parse_options
from .state import ViewerOptions


def run_viewer(argv_or_options=None, backend=None) -> int:
    """Open the viewer with ``ViewerOptions`` or a command line (None: ``sys.argv``); see
    ``pixelview.viewer.app.run_viewer``."""
    from .app import run_viewer as _run     # the window toolkit: heavy

    options = argv_or_options if isinstance(argv_or_options, ViewerOptions) else \
        parse_options(argv_or_options)
    return _run(options, backend=backend)


__all__ = ["run_viewer"]
