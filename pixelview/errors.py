"""pixelview's own error types. Every failure a user can cause ends in one of these, with a
one-line message that names the file (where there is one) and the cause."""

from __future__ import annotations

import os


class PixelviewError(Exception):
    """Base of every error pixelview reports to a user. ``str(e)`` is one line."""

    def __str__(self) -> str:
        return " ".join(super().__str__().split())


class PixelviewWarning(UserWarning):
    """What a library call (``pixelview.render``, ``pixelview.sprite_sheet``) warns of: a model's
    repairs and refusals, one line each (the CLI prints the same lines on stderr)."""


class ParamError(PixelviewError, ValueError):
    """A parameter outside its range or choices."""


class LoadError(PixelviewError):
    """A model or image that cannot be loaded. ``path`` names the file, ``cause`` says why."""

    def __init__(self, path: str | os.PathLike, cause: str):
        self.path = os.fspath(path)
        self.cause = " ".join(str(cause).split())
        super().__init__(f"{os.path.basename(self.path) or self.path}: {self.cause}")


class GPUError(PixelviewError):
    """No usable OpenGL context, or a GL feature the chain needs is missing."""
