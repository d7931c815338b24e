"""Following files on disk (issue 12, the artist's loop; docs/watch.md).

``FileWatcher(files)`` watches the folders that hold ``files`` with ``watchfiles`` (inotify on
Linux, FSEvents / ReadDirectoryChangesW elsewhere; no polling loop of ours) on a thread of its own
and collects the changes to those files. Folders, not the files themselves, are watched: an
editor that saves by writing a temporary file and renaming it over the model replaces the file's
inode, and a watch on the old inode would go quiet.

Writes are grouped: a change is reported once the files have been quiet for ``settle_ms`` (an
editor writes a glTF and its .bin in several steps), and at most every ``max_group_ms`` while
writes go on. The changes collect in one set until taken, so a storm of writes (a file rewritten
100 times a second) gives a single pending change, never a queue.
"""

from __future__ import annotations

import os
import sys
import threading
from pathlib import Path

from .errors import PixelviewError
from .scene.objects import side_file   # MODEL.pixelview.json (docs/objects.md)

#: quiet time (ms) after the last write before a change is reported
SETTLE_MS = 250
#: longest time (ms) that changes are grouped while writes go on
MAX_GROUP_MS = 2000


def _real(p) -> str:
    return os.path.realpath(os.fspath(p))


class FileWatcher:
    """Collects changes (written, created, deleted, renamed away) to a set of files."""

    def __init__(self, files=(), settle_ms: int = SETTLE_MS,
                 max_group_ms: int = MAX_GROUP_MS) -> None:
        self.settle_ms, self.max_group_ms = int(settle_ms), int(max_group_ms)
        self._cond = threading.Condition()
        self._pending: set[str] = set()
        self._files: frozenset[str] = frozenset()
        self._thread: threading.Thread | None = None
        self._stop: threading.Event | None = None
        self._ready: threading.Event | None = None   # set once the watch of these files runs
        self.error: str | None = None       # why watching stopped, if it did
        self.batches = 0                     # groups of changes reported so far
        self.set_files(files)

    @property
    def files(self) -> frozenset[str]:
        return self._files

    @property
    def watching(self) -> bool:
        """The folders' watch is running: a write from now on is seen (one before it may not
        be; watchfiles starts its watch on its thread a moment after ``set_files``)."""
        return self._ready is not None and self._ready.is_set()

    def set_files(self, files) -> None:
        """Watch these files from now on (real paths; their folders must exist)."""
        files = frozenset(_real(f) for f in files)
        if files == self._files and self._thread is not None and self._thread.is_alive():
            return
        self._halt()
        self._files = files
        folders = sorted({os.path.dirname(f) for f in files if os.path.isdir(os.path.dirname(f))})
        if not folders:
            return
        self._stop, self._ready = threading.Event(), threading.Event()
        self._thread = threading.Thread(target=self._run,
                                        args=(folders, files, self._stop, self._ready),
                                        name="pixelview-watch", daemon=True)
        self._thread.start()

    def _run(self, folders, files, stop, ready) -> None:
        import watchfiles  # heavy: watchfiles

        def wanted(change, path: str) -> bool:
            return path in files or _real(path) in files

        try:
            for changes in watchfiles.watch(*folders, watch_filter=wanted,
                                            debounce=self.max_group_ms, step=self.settle_ms,
                                            stop_event=stop, recursive=False,
                                            raise_interrupt=False, rust_timeout=500,
                                            yield_on_timeout=True):
                ready.set()          # the first yield (a change, or 500 ms of none): watching
                hit = {_real(p) for _, p in changes} & files
                if hit:
                    with self._cond:
                        self._pending |= hit
                        self.batches += 1
                        self._cond.notify_all()
        except Exception as e:  # noqa: BLE001 - a folder removed, a watch limit reached
            with self._cond:
                self.error = f"watching stopped ({type(e).__name__}: {e})"
                self._cond.notify_all()

    def take(self) -> set[str]:
        """The files changed since the last call (empty: none)."""
        with self._cond:
            out, self._pending = self._pending, set()
            return out

    def wait(self, timeout: float | None = None) -> set[str]:
        """Block until a change (or ``timeout`` seconds, or watching stops); then ``take()``."""
        with self._cond:
            self._cond.wait_for(lambda: self._pending or self.error, timeout)
        return self.take()

    def _halt(self) -> None:
        if self._stop is not None:
            self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self._thread = self._stop = self._ready = None

    def close(self) -> None:
        self._halt()
        self._files = frozenset()




def files_of(scene_or_error, model) -> list[str]:
    """What to watch for a model: the files a load read (``Scene.files`` or a LoadError's
    ``files``), else the model file alone; always with the model's side file."""
    files = list(getattr(scene_or_error, "files", None) or [model])
    return [_real(f) for f in files] + [_real(side_file(model))]


def _print_flush(text: str) -> None:
    print(text, flush=True)


def _print_error(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def follow(model, render_once, say=_print_flush, error=_print_error,
           watcher: FileWatcher | None = None, stop: threading.Event | None = None) -> int:
    """The ``--watch`` loop of ``pixelview render`` and ``pixelview sprites``: ``render_once()``
    now and after every change to the model or a file it references, until Ctrl-C (or
    ``stop``). ``render_once`` returns what it loaded (its ``files`` are watched next) and raises
    PixelviewError on bad input: the error is said in one line and the loop goes on. Returns 0."""
    watcher = watcher or FileWatcher()
    watcher.set_files(files_of(None, model))   # from the start: a write during the first render
    stop = stop or threading.Event()
    first = True
    try:
        while not stop.is_set():
            try:
                loaded = render_once()
            except PixelviewError as e:
                error(f"pixelview: error: {e} (watching for the next change)")
                loaded = e
            before = watcher.files
            watcher.set_files(files_of(loaded, model))
            if watcher.files != before or first:
                say(f"pixelview: watching {len(watcher.files)} files of {Path(model).name} "
                    "(Ctrl-C to stop)")
            first = False
            changed: set[str] = set()
            while not changed and not stop.is_set():
                changed = watcher.wait(timeout=0.5)
                if watcher.error:
                    error(f"pixelview: error: {watcher.error}")
                    return 2
            if changed and not os.path.exists(model):
                error(f"pixelview: {Path(model).name} was deleted or renamed; the last image "
                      "stays, waiting for it to come back")
                while not os.path.exists(model) and not stop.is_set():
                    watcher.wait(timeout=0.5)
                watcher.wait(timeout=watcher.settle_ms / 1000.0)   # its writes, as one change
    except KeyboardInterrupt:
        pass
    finally:
        watcher.close()
    return 0
