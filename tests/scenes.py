"""Test scenes live in the package (``pixelview.testing.scenes``); this name stays for the
tests that import ``scenes``."""

from pixelview.testing.scenes import item_from_mesh, primitive_scene  # noqa: F401
