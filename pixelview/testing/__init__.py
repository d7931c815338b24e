"""Tools for testing pixelview (harnesses that the tests and a long run share)."""
