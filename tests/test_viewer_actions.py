"""The viewer's action registry (pixelview/viewer/actions.py): one table behind the menu, the
keys, the help sheet and the panel buttons; an unknown action is an error."""

from __future__ import annotations

import pytest

from pixelview.viewer import actions
from pixelview.viewer.shortcuts import SHORTCUTS


def test_the_registry_is_the_one_table():
    names = [a.name for a in actions.ACTIONS]
    assert len(names) == len(set(names))
    keyed = [a for a in actions.ACTIONS if a.key]
    assert [(s.key, s.ctrl, s.shift, s.action) for s in SHORTCUTS] == \
        [(a.key, a.ctrl, a.shift, a.name) for a in keyed]
    for a in keyed:
        assert actions.find(a.key, a.ctrl, a.shift) is a
    assert actions.button("screenshot") == "Screenshot (F12)"
    assert actions.key_label(actions.get("lights_down")) == "Shift+L"


def test_unknown_actions_fail_and_deferred_ones_wait_for_a_frame(headless_viewer, tmp_path):
    v = headless_viewer(size=(480, 320), screenshot_dir=str(tmp_path))
    v.frame()
    with pytest.raises(ValueError, match="unknown viewer action 'screenshoot'"):
        v.core.do("screenshoot")
    v.core.do("screenshot")
    assert v.core.last_screenshot is None and "screenshot" in v.core._pending
    v.frame()
    assert v.core.last_screenshot is not None and not v.core._pending


def test_an_export_error_reaches_the_banner_in_one_line(headless_viewer, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    v = headless_viewer(size=(480, 320), screenshot_dir=str(blocker / "shots"))
    v.frame()
    v.core.do("screenshot")
    v.frame()
    assert v.core.error.startswith("screenshot: ") and "\n" not in v.core.error
