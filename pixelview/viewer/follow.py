"""The viewer's watch (issue 12; docs/watch.md): the model is reloaded when it, or a file it
references (.bin, textures, .mtl, its MODEL.pixelview.json), changes on disk.

``Follower`` is ticked once a frame by ``ViewerCore``. It owns a :class:`~pixelview.watch.
FileWatcher` (watchfiles on a thread) and turns its changes into a reload through the viewer's
``BackgroundLoader``: the reload parses off the render thread like any open, the camera and the
parameters are the viewer's and stay as they are, a broken or half-written file is reported and
the last good model stays, a deleted or renamed model file is reported once and nothing is
loaded until it is back. A storm of writes gives one pending change (a set), and the loader runs
one parse at a time with at most the newest request queued, so no reloads pile up.

A file the user opens that is refused (another model stays on screen) is followed *beside* the
model shown: a fix of the refused file loads it (what the user asked for), and a save of the
model shown still reloads that one (it is what the window shows; docs/watch.md).
"""

from __future__ import annotations

import os
from pathlib import Path

from ..watch import FileWatcher, files_of


def reset_player(player, scene, prefer, keep_time: bool) -> None:
    """``player.reset`` for a new scene; on a reload of the same model (``keep_time``) the
    clip playing (by name), its time and play state are kept when the reloaded model still has
    that clip."""
    clip = player.names[player.clip] if keep_time and player.clip is not None else None
    t, playing = player.time, player.playing
    player.reset(scene, clip if clip is not None else prefer)
    if clip is not None and player.clip is not None and player.names[player.clip] == clip:
        player.time, player.playing = t, playing


class Follower:
    def __init__(self, enabled: bool = False) -> None:
        self.enabled = enabled
        self.model: str | None = None        # the model path being followed (the one shown)
        self.reloads = 0                      # reloads started by a change
        self.missing = False                  # the model file is gone (said once)
        self._watcher: FileWatcher | None = None
        self._files: list[str] = []
        # a file opened and refused while ``model`` stays shown: (path, the files its load read)
        self._refused: tuple[str, list[str]] | None = None
        self._reloading: str | None = None    # the path of the reload this follower started

    def set_enabled(self, on: bool) -> None:
        self.enabled = bool(on)
        if not self.enabled and self._watcher is not None:
            self._watcher.close()
            self._watcher = None
        elif self.enabled:
            self._watch()

    def loaded(self, path: str, scene) -> None:
        """A load of ``path`` gave ``scene``, now shown: follow what it read. A refused file
        stays followed only past a reload of the model shown that this follower started (its
        save); a model the user opened replaces it."""
        path = os.fspath(path)
        if self._refused is not None and (path == self._refused[0] or path != self._reloading):
            self._refused = None       # kept past the watch's own reload of the model shown
        self._reloading = None
        self.model = path
        self._files = files_of(scene, path)
        self.missing = False
        self._watch()

    def refused(self, path: str, result) -> None:
        """A load of ``path`` failed (``result``: its LoadResult, whose error lists the files it
        read) and the model shown stays: follow ``path`` too, so a fixed file loads. Where
        ``path`` is the model shown (a broken save of it) or nothing is shown yet, it is the
        model followed."""
        path = os.fspath(path)
        self._reloading = None
        files = files_of(result, path)
        if self.model is None or path == self.model:
            self.model, self._files, self._refused = path, files, None
        else:
            self._refused = (path, files)
        self.missing = False
        self._watch()

    def watched_files(self) -> list[str]:
        extra = self._refused[1] if self._refused is not None else []
        return list(dict.fromkeys(self._files + extra))

    def _watch(self) -> None:
        files = self.watched_files()
        if not self.enabled or not files:
            return
        if self._watcher is None:
            self._watcher = FileWatcher(files)
        else:
            self._watcher.set_files(files)

    def watching(self, path: str | None = None) -> bool:
        """The followed files are being watched (a save from now on reloads): those of the
        model shown, and of ``path`` where it is given (the model or the refused file)."""
        if self._watcher is None or not self._watcher.watching:
            return False
        if path is None:
            return True
        path = os.path.realpath(os.fspath(path))
        return path in self._watcher.files

    def tick(self, core) -> None:
        """Once a frame: start a reload if a watched file changed (and the model is there): of
        the refused file where one of its files changed, else of the model shown."""
        if self._watcher is None or self.model is None:
            return
        if self._watcher.error:
            core.show_error(f"watch: {self._watcher.error}")
            self._watcher.close()
            self._watcher = None
            return
        changed = self._watcher.take()
        if not changed:
            return
        target = self.model
        if self._refused is not None and changed & set(self._refused[1]):
            target = self._refused[0]
        name = Path(target).name
        if not os.path.exists(target):
            if not self.missing:
                self.missing = True
                core.show_error(f"{name} was deleted or renamed; the last model stays "
                                "(it reloads when the file is back)")
            return
        self.missing = False
        self.reloads += 1
        self._reloading = target
        core.say(f"{name} changed on disk: reloading", 3.0)
        core.loader.request(target)

    def state(self) -> dict:
        return {"enabled": self.enabled,
                "files": sorted(self.watched_files()) if self.enabled else [],
                "refused": self._refused[0] if self._refused is not None else None,
                "reloads": self.reloads, "missing": self.missing}

    def close(self) -> None:
        if self._watcher is not None:
            self._watcher.close()
            self._watcher = None
