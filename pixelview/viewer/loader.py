"""Model loading off the render thread.

``BackgroundLoader.request(path)`` parses on a worker thread (``load_fn(path) -> Scene``);
``poll()``, called by the render loop once a frame, hands back the finished result, so the GPU
upload (``pipeline.set_scene``) happens on the render thread. One parse runs at a time; asking
again while one runs queues the newest path (older queued ones are dropped).
"""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable

from ..errors import PixelviewError
from ..scene.readers.progress import LoadCancelled, LoadProgress, tracking


@dataclass
class LoadResult:
    path: str
    scene: Any = None
    error: str | None = None
    seconds: float = 0.0
    cancelled: bool = False     # cancelled by the user (or by a newer request)
    files: list | None = None   # a failed load: the files it had read (LoadError.files)

    @property
    def ok(self) -> bool:
        return self.error is None


def error_line(path, exc: BaseException) -> str:
    """One line naming the file and the cause; pixelview's errors already are one line."""
    if isinstance(exc, PixelviewError):
        return str(exc)
    text = " ".join(str(exc).split()) or type(exc).__name__
    return f"{os.path.basename(os.fspath(path))}: {type(exc).__name__}: {text}"


class BackgroundLoader:
    def __init__(self, load_fn: Callable[[str], Any]) -> None:
        self.load_fn = load_fn
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="pixelview-load")
        self._lock = threading.Lock()
        self._running: tuple[str, Future] | None = None
        self._queued: str | None = None
        self._started = 0.0
        self._progress = LoadProgress()

    def _parse(self, path: str, progress: LoadProgress) -> LoadResult:
        t0 = time.perf_counter()
        try:
            with tracking(progress):
                scene = self.load_fn(path)
        except LoadCancelled:
            return LoadResult(path, error="cancelled", seconds=time.perf_counter() - t0,
                              cancelled=True)
        except Exception as e:  # noqa: BLE001 - reported to the user as one line
            return LoadResult(path, error=error_line(path, e), seconds=time.perf_counter() - t0,
                              files=getattr(e, "files", None))
        return LoadResult(path, scene=scene, seconds=time.perf_counter() - t0)

    def request(self, path) -> None:
        """Parse ``path``. While another parse runs, that one is cancelled (at its next phase)
        and ``path`` starts when it has stopped: the newest request wins, and only one parse
        ever runs."""
        path = os.fspath(path)
        with self._lock:
            if self._running is None:
                self._start(path)
            else:
                self._queued = path
                if self._running[0] != path:
                    self._progress.cancel()

    def cancel(self) -> bool:
        """Cancel the running parse (its result comes back from ``poll`` as cancelled) and
        drop a queued one. False when nothing was running."""
        with self._lock:
            self._queued = None
            if self._running is None:
                return False
            self._progress.cancel()
            return True

    @property
    def progress(self) -> str:
        """What the running parse is doing ('parsing', 'normals mesh ...'), or ''."""
        with self._lock:
            return self._progress.text if self._running else ""

    def _start(self, path: str) -> None:
        self._started = time.perf_counter()
        self._progress = LoadProgress()
        self._running = (path, self._pool.submit(self._parse, path, self._progress))

    def poll(self) -> LoadResult | None:
        """The finished load, if one finished since the last call (else None)."""
        with self._lock:
            if self._running is None or not self._running[1].done():
                return None
            result = self._running[1].result()
            self._running = None
            if self._queued is not None:
                self._start(self._queued)
                self._queued = None
            return result

    @property
    def busy(self) -> str | None:
        """The path being parsed, or None."""
        with self._lock:
            return self._running[0] if self._running else None

    @property
    def elapsed(self) -> float:
        return time.perf_counter() - self._started if self.busy else 0.0

    def wait(self, timeout: float = 30.0) -> None:
        """Block until the running parse is done (its result still comes from ``poll``)."""
        with self._lock:
            running = self._running
        if running is not None:
            running[1].result(timeout=timeout)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)
