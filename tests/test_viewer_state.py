"""The viewer's state in one place (viewer/state.py, issue 25 item 4): the fields of
``ViewerState`` are read-only on the core, actions return what they ask for and the core
applies it."""

from __future__ import annotations

import pytest

from pixelview.viewer import actions
from pixelview.viewer.state import FIELDS, ViewerState


def test_nothing_outside_the_core_writes_its_state(headless_viewer):
    v = headless_viewer(size=(320, 200), open_default=False)
    core = v.core
    for name in FIELDS:
        with pytest.raises(AttributeError):
            setattr(core, name, getattr(core, name))
    assert isinstance(core.view, ViewerState)


def test_actions_return_what_they_ask_and_the_core_applies_it(headless_viewer):
    v = headless_viewer(size=(320, 200), open_default=False)
    core = v.core
    before = core.view
    asked = actions.get("toggle_panel").run(core)
    assert asked == {"show_panel": not before.show_panel}
    assert core.view is before                    # asking changed nothing
    core.do("toggle_panel")
    assert core.view == before.replace(show_panel=not before.show_panel)
    size = core.params.pixelate.pixel_size
    core.do("pixel_size_up")
    assert core.params.pixelate.pixel_size == size + 1
    assert core.view.replace(params=before.params) == before.replace(
        show_panel=not before.show_panel)        # nothing else moved
    core.apply(stage="edges")
    assert core.next_stage(1) != "edges" and core.stage == "edges"
