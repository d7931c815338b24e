"""State shared by the readers while one model file loads: its path, its resolver, the warnings
so far and the texture budget."""

from __future__ import annotations

import os
from pathlib import Path
from typing import NoReturn

from ...errors import LoadError
from .limits import LoadLimits
from .progress import current
from .resolve import SafeResolver

#: Most warnings kept per file; the rest are summarised in one line.
MAX_WARNINGS = 40


class LoadContext:
    def __init__(self, path: str | os.PathLike, limits: LoadLimits | None = None):
        self.path = Path(path)
        self.limits = limits or LoadLimits()
        self.progress = current()
        self.name = self.path.name or str(self.path)
        self.resolver = SafeResolver(self.path.parent if str(self.path.parent) else ".")
        self.warnings: list[str] = []
        self._dropped_warnings = 0
        #: texture pixels decoded so far (see images.MAX_TOTAL_PIXELS)
        self.texture_pixels = 0

    def step(self, stage: str, detail: str = "") -> None:
        """A phase of the load begins: reported to a tracking caller, where a cancellation
        takes effect (see :mod:`.progress`)."""
        if self.progress is not None:
            self.progress.step(self, stage, detail)

    def fail(self, cause: str) -> NoReturn:
        raise LoadError(self.path, cause)

    def warn(self, message: str) -> None:
        line = " ".join(str(message).split())
        if line in self.warnings:
            return
        if len(self.warnings) < MAX_WARNINGS:
            self.warnings.append(line)
        else:
            self._dropped_warnings += 1

    def final_warnings(self) -> list[str]:
        out = list(self.warnings)
        if self._dropped_warnings:
            out.append(f"... and {self._dropped_warnings} more warnings")
        return out
