"""A model load's progress and its cancellation, for a caller on another thread (the viewer).

The loading thread runs ``load_scene`` inside ``tracking(progress)``; the loader then reports
each phase (``reading``, ``parsing``, ``cleaning up`` per mesh, ``normals``) through
:meth:`LoadProgress.step`, which is also where a cancellation takes effect: the next step
raises :class:`LoadCancelled` (a LoadError: the caller keeps the model it had). Outside
``tracking`` a step costs nothing and nothing can cancel.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager

from ...errors import LoadError


class LoadCancelled(LoadError):
    """The load was cancelled by the user (not a fault of the file)."""


class LoadProgress:
    def __init__(self) -> None:
        self.stage = "starting"
        self.detail = ""
        self._cancel = threading.Event()

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    def step(self, ctx, stage: str, detail: str = "") -> None:
        if self._cancel.is_set():
            raise LoadCancelled(ctx.path, "load cancelled")
        self.stage, self.detail = stage, detail

    @property
    def text(self) -> str:
        return f"{self.stage} {self.detail}".strip()


_local = threading.local()


def current() -> LoadProgress | None:
    return getattr(_local, "progress", None)


@contextmanager
def tracking(progress: LoadProgress):
    """Loads on this thread report to ``progress`` (and can be cancelled through it)."""
    prev = current()
    _local.progress = progress
    try:
        yield progress
    finally:
        _local.progress = prev
