"""The viewer's watch when a file the user opens is refused (docs/watch.md, "A file that is
refused"): the model shown stays and stays followed (a save of it reloads it), and the refused
file is followed beside it (a fix of it loads it). Found by the hour soak (issue 14): before,
the refused file replaced the model shown as the one followed, so a save of the model on screen
went unseen. Headless ``ViewerCore`` with a real watch (watchfiles on its thread); every wait
is for a state, with a generous timeout."""

from __future__ import annotations

from test_watch import PYRAMID_OBJ, wait_until


def _frames_until(v, pred, what):
    return wait_until(lambda: (v.frame(), pred())[1], 60, what)


def _open(v, path):
    v.core.open(str(path))
    v.core.loader.wait()
    v.frame()


def test_a_refused_file_is_followed_beside_the_model_shown(headless_viewer, tmp_path, cube_obj):
    shown, other = tmp_path / "a" / "shown.obj", tmp_path / "b" / "broken.obj"
    shown.parent.mkdir()
    other.parent.mkdir()
    shown.write_text(cube_obj)
    other.write_text("v 0 0 0\nf 1 2 3\n")            # an index past the vertices: refused
    v = headless_viewer(size=(320, 200), watch=True)
    core = v.core
    _open(v, shown)
    assert core.model == str(shown) and core.error is None
    _open(v, other)
    assert core.model == str(shown) and core.error is not None    # refused: the model stays
    state = core.follow.state()
    assert state["refused"] == str(other)
    assert str(shown) in state["files"] and str(other) in state["files"]

    # a save of the model shown reloads it, and the refused file stays followed
    _frames_until(v, lambda: core.follow.watching(str(shown)) and core.follow.watching(str(other)),
                  "the watch of both files")
    before = core.follow.reloads
    shown.write_text(PYRAMID_OBJ)
    _frames_until(v, lambda: core.follow.reloads > before and core.loader.busy is None
                  and "6 triangles" in (core.model_info or ""), "the reload of the model shown")
    assert core.model == str(shown)
    assert core.follow.state()["refused"] == str(other)

    # a fix of the refused file loads it; it is then the one model followed
    _frames_until(v, lambda: core.follow.watching(str(other)), "the watch after the reload")
    other.write_text(cube_obj)
    _frames_until(v, lambda: core.model == str(other), "the fixed file loaded")
    assert core.error is None
    state = core.follow.state()
    assert state["refused"] is None and str(shown) not in state["files"]


def test_opening_a_model_again_drops_the_refused_file(headless_viewer, tmp_path, cube_obj):
    shown, other = tmp_path / "shown.obj", tmp_path / "broken.obj"
    shown.write_text(cube_obj)
    other.write_text("not an obj\x00\x01")
    v = headless_viewer(size=(320, 200), watch=True)
    _open(v, shown)
    _open(v, other)
    assert v.core.follow.state()["refused"] == str(other)
    _open(v, shown)                                   # the user opens the shown model again
    state = v.core.follow.state()
    assert state["refused"] is None and str(other) not in state["files"]


def test_a_broken_save_of_the_model_shown_keeps_it_followed(headless_viewer, tmp_path, cube_obj):
    shown = tmp_path / "shown.obj"
    shown.write_text(cube_obj)
    v = headless_viewer(size=(320, 200), watch=True)
    core = v.core
    _open(v, shown)
    _frames_until(v, lambda: core.follow.watching(str(shown)), "the watch")
    shown.write_text("v 0 0 0\nf 1 2 3\n")            # a broken save
    _frames_until(v, lambda: core.error is not None and core.loader.busy is None,
                  "the broken save refused")
    assert core.model == str(shown) and core.follow.state()["refused"] is None
    shown.write_text(PYRAMID_OBJ)                     # fixed: it loads
    _frames_until(v, lambda: core.error is None and "6 triangles" in (core.model_info or ""),
                  "the fixed save loaded")
