"""The independent ``.aseprite`` reader lives in the package (``pixelview.testing.ase_reader``,
shared with scripts/sprite_images.py); this name stays for the tests that import
``ase_reader``."""

from pixelview.testing.ase_reader import Cursor, frame_rgba, read  # noqa: F401
