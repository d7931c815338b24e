"""The viewer's watch (issue 12; docs/watch.md): the model is reloaded when it, or a file it
references (.bin, textures, .mtl, its MODEL.pixelview.json), changes on disk.

``Follower`` is ticked once a frame by ``ViewerCore``. It owns a :class:`~pixelview.watch.
FileWatcher` (watchfiles on a thread) and turns its changes into a reload through the viewer's
``BackgroundLoader``: the reload parses off the render thread like any open, the camera and the
parameters are the viewer's and stay as they are, a broken or half-written file is reported and
the last good model stays, a deleted or renamed model file is reported once and nothing is
loaded until it is back. A storm of writes gives one pending change (a set), and the loader runs
one parse at a time with at most the newest request queued, so no reloads pile up.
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
        self.model: str | None = None        # the model path being followed
        self.reloads = 0                      # reloads started by a change
        self.missing = False                  # the model file is gone (said once)
        self._watcher: FileWatcher | None = None
        self._files: list[str] = []

    def set_enabled(self, on: bool) -> None:
        self.enabled = bool(on)
        if not self.enabled and self._watcher is not None:
            self._watcher.close()
            self._watcher = None
        elif self.enabled:
            self._watch()

    def loaded(self, path: str, scene_or_result) -> None:
        """A load of ``path`` finished (a Scene, or a failed LoadResult): watch what it read."""
        self.model = os.fspath(path)
        self._files = files_of(scene_or_result, self.model)
        self.missing = False
        self._watch()

    def _watch(self) -> None:
        if not self.enabled or not self._files:
            return
        if self._watcher is None:
            self._watcher = FileWatcher(self._files)
        else:
            self._watcher.set_files(self._files)

    def watching(self) -> bool:
        """The followed model's files are being watched (a save from now on reloads it)."""
        return self._watcher is not None and self._watcher.watching

    def tick(self, core) -> None:
        """Once a frame: start a reload if a watched file changed (and the model is there)."""
        if self._watcher is None or self.model is None:
            return
        if self._watcher.error:
            core.show_error(f"watch: {self._watcher.error}")
            self._watcher.close()
            self._watcher = None
            return
        if not self._watcher.take():
            return
        name = Path(self.model).name
        if not os.path.exists(self.model):
            if not self.missing:
                self.missing = True
                core.show_error(f"{name} was deleted or renamed; the last model stays "
                                "(it reloads when the file is back)")
            return
        self.missing = False
        self.reloads += 1
        core.say(f"{name} changed on disk: reloading", 3.0)
        core.loader.request(self.model)

    def state(self) -> dict:
        return {"enabled": self.enabled, "files": sorted(self._files) if self.enabled else [],
                "reloads": self.reloads, "missing": self.missing}

    def close(self) -> None:
        if self._watcher is not None:
            self._watcher.close()
            self._watcher = None
