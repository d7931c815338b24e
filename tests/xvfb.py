"""The window-test helpers live in the package (``pixelview.testing.xvfb``); this name stays
for the tests and scripts that import ``xvfb``."""

from pixelview.testing.xvfb import *  # noqa: F401,F403
from pixelview.testing.xvfb import NoDisplay, ViewerProcess, Xvfb  # noqa: F401
