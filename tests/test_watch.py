"""Watch and reload (issue 12, docs/watch.md): the files a load read, the watcher (watchfiles on
a thread: grouped writes, a storm as one change, rename-over saves, deletions), and the
``--watch`` loops of ``pixelview render`` and ``pixelview sprites``. Every wait is for a state
(a change seen, a line written), with a generous timeout; none counts seconds."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from pixelview.errors import LoadError
from pixelview.scene.readers.load import load_scene
from pixelview.watch import FileWatcher, files_of, follow, side_file

from loader_util import MODELS

PYRAMID_OBJ = "\n".join(["v 0 0 0", "v 1 0 0", "v 1 0 1", "v 0 0 1", "v 0.5 2 0.5",
                         "f 1 2 3", "f 1 3 4", "f 1 5 2", "f 2 5 3", "f 3 5 4", "f 4 5 1"]) + "\n"


def wait_until(pred, timeout=30.0, what="the state", act=None, every=1.0):
    """Poll ``pred`` until true; ``act()`` first and again every ``every`` seconds (a write
    repeated until it is seen: the watch is set up on a thread that cannot say when it is)."""
    end = time.monotonic() + timeout
    next_act = 0.0
    while time.monotonic() < end:
        if act is not None and time.monotonic() >= next_act:
            act()
            next_act = time.monotonic() + every
        v = pred()
        if v:
            return v
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


def primed(w: FileWatcher, f: Path) -> None:
    """Until the watcher (set up on its own thread) sees a write of ``f``: then it watches."""
    wait_until(lambda: (f.write_text(f.read_text()), w.wait(0.5))[1], 30, "the watch")
    w.take()


def test_a_load_reports_the_files_it_read(tmp_path):
    box = MODELS / "BoxTextured-glTF"
    if not box.exists():
        pytest.skip("test models not here")
    shutil.copytree(box, tmp_path / "box")
    s = load_scene(tmp_path / "box" / "BoxTextured.gltf")
    assert [Path(f).name for f in s.files] == ["BoxTextured.gltf", "BoxTextured0.bin",
                                                "CesiumLogoFlat.png"]
    obj = MODELS / "tinyobjloader" / "cornell_box.obj"
    assert [Path(f).name for f in load_scene(obj).files] == ["cornell_box.obj",
                                                              "cornell_box.mtl"]
    # a failed load still names what it looked for: the missing .bin appears -> a reload
    (tmp_path / "box" / "BoxTextured0.bin").unlink()
    with pytest.raises(LoadError) as e:
        load_scene(tmp_path / "box" / "BoxTextured.gltf")
    assert [Path(f).name for f in e.value.files] == ["BoxTextured.gltf", "BoxTextured0.bin"]
    watched = files_of(e.value, tmp_path / "box" / "BoxTextured.gltf")
    assert watched[-1] == os.path.realpath(side_file(tmp_path / "box" / "BoxTextured.gltf"))
    assert side_file("a/m.glb") == Path("a/m.glb.pixelview.json")


def test_watcher_sees_writes_rename_over_saves_and_deletions_only_of_its_files(tmp_path):
    f = tmp_path / "m.obj"
    f.write_text("v 0 0 0\n")
    w = FileWatcher([f], settle_ms=50)
    try:
        primed(w, f)
        (tmp_path / "other.txt").write_text("x")
        f.write_text("v 1 0 0\n")
        assert w.wait(20) == {str(f.resolve())}
        tmp = tmp_path / "m.obj.tmp~"
        tmp.write_text("v 2 0 0\n")
        os.replace(tmp, f)                     # how many editors save
        assert w.wait(20) == {str(f.resolve())}
        f.unlink()
        assert w.wait(20) == {str(f.resolve())}
        assert w.take() == set()               # other.txt and the temporary file: not ours
    finally:
        w.close()


def test_a_storm_of_writes_is_one_pending_change(tmp_path):
    f = tmp_path / "m.obj"
    f.write_text("v 0 0 0\n")
    w = FileWatcher([f])      # the default grouping: 250 ms quiet, at most 2 s
    try:
        primed(w, f)
        b0 = w.batches
        t0 = time.monotonic()
        for i in range(100):  # 100 rewrites in about a second
            f.write_text(f"v {i} 0 0\n")
            time.sleep(0.01)
        storm = time.monotonic() - t0
        wait_until(lambda: w.batches > b0, 30, "the change")
        changed = w.take()
        assert changed == {str(f.resolve())}
        # the writes were grouped: a batch ends after 250 ms of quiet or 2 s of writes, so a
        # quiet machine gives 1-2; a loaded one (a sleep stretched past 250 ms) a few more:
        # the bound is loose, the point is that 100 writes are nowhere near 100 reloads
        assert w.batches - b0 <= 10, (w.batches - b0, storm)
    finally:
        w.close()


def test_follow_rerenders_on_change_keeps_going_after_errors_and_deletion(tmp_path, cube_obj):
    f = tmp_path / "m.obj"
    f.write_text(cube_obj)
    counts, errors, said = [], [], []

    def once():
        s = load_scene(f)
        counts.append(s.triangle_count)
        return s

    stop = threading.Event()
    w = FileWatcher(settle_ms=50)
    t = threading.Thread(target=follow, args=(f, once),
                         kwargs=dict(say=said.append, error=errors.append, watcher=w, stop=stop))
    t.start()
    try:
        wait_until(lambda: counts == [12] and said, 60, "the first render")
        wait_until(lambda: counts[-1:] == [6], 30, "the re-render",
                   act=lambda: f.write_text(PYRAMID_OBJ))
        n = len(counts)
        side = side_file(f)                             # the side file is watched too
        wait_until(lambda: len(counts) > n, 30, "the side file's re-render",
                   act=lambda: side.write_text('{"x": {"outline": false}}'))
        f.write_text("garbage\n")                         # broken: one line, the loop goes on
        wait_until(lambda: errors, 30, "the error")
        assert "m.obj: nothing to render" in errors[0] and "\n" not in errors[0]
        f.unlink()
        wait_until(lambda: len(errors) >= 2, 30, "the deletion")
        assert "deleted or renamed" in errors[1]
        n = len(counts)
        f.write_text(cube_obj)                            # back: rendered again
        wait_until(lambda: len(counts) > n and counts[-1] == 12, 30, "the file's return")
    finally:
        stop.set()
        t.join(30)
    assert not t.is_alive()


def _run(args, cwd):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "pixelview", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


class Lines:
    """A subprocess's output lines, read on a thread."""

    def __init__(self, proc):
        self.lines: list[str] = []
        self._t = threading.Thread(target=self._read, args=(proc,), daemon=True)
        self._t.start()

    def _read(self, proc):
        for line in proc.stdout:
            self.lines.append(line.rstrip("\n"))

    def count(self, text):
        return sum(text in line for line in self.lines)


@pytest.mark.slow
@pytest.mark.parametrize("command", ["render", "sprites"])
def test_cli_watch_rerenders_on_each_change(tmp_path, cube_obj, command):
    f = tmp_path / "m.obj"
    f.write_text(cube_obj)
    out = tmp_path / "out.png"
    extra = ["--size", "160x100"] if command == "render" else ["--directions", "2", "--size", "16"]
    proc = _run([command, str(f), "-o", str(out), "--watch", *extra], tmp_path)
    lines = Lines(proc)
    try:
        wait_until(lambda: lines.count("watching") and lines.count("wrote"), 120,
                   "the first image")
        first = out.read_bytes()
        wait_until(lambda: lines.count("wrote") >= 2, 60, "the second image",
                   act=lambda: f.write_text(PYRAMID_OBJ), every=5.0)
        assert out.read_bytes() != first
        f.write_text("garbage\n")
        wait_until(lambda: lines.count("pixelview: error: m.obj: nothing to render"), 60,
                   "the error")
        assert proc.poll() is None                 # still watching
    finally:
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(30)
    assert rc == 0, "\n".join(lines.lines)


def test_sprites_watch_needs_one_model(tmp_path, cube_obj):
    (tmp_path / "a.obj").write_text(cube_obj)
    (tmp_path / "b.obj").write_text(cube_obj)
    r = subprocess.run([sys.executable, "-m", "pixelview", "sprites", str(tmp_path), "-o",
                        str(tmp_path / "out"), "--watch"], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2 and r.stderr.strip().count("\n") == 0
    assert "--watch follows one model file" in r.stderr


def test_a_reload_keeps_the_animation_clock():
    from types import SimpleNamespace as NS

    from pixelview.viewer.animation import AnimationPlayer
    from pixelview.viewer.follow import reset_player

    walk = NS(animations=[NS(name="idle", duration=1.0), NS(name="walk", duration=2.0)])
    p = AnimationPlayer()
    reset_player(p, walk, None, keep_time=False)
    p.clip, p.time, p.playing = 1, 1.25, False
    reset_player(p, walk, None, keep_time=True)          # the same model saved again
    assert (p.names[p.clip], p.time, p.playing) == ("walk", 1.25, False)
    reset_player(p, walk, None, keep_time=False)         # another model: from the start
    assert (p.clip, p.time) == (0, 0.0)
    p.clip, p.time = 1, 1.5
    reset_player(p, NS(animations=[NS(name="idle", duration=1.0)]), None, keep_time=True)
    assert (p.clip, p.time) == (0, 0.0)                  # the clip is gone: from the start
