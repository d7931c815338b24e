"""The render fuzz harness (pixelview/testing/fuzz_render.py): CI runs a short subset of the
seeded cases (every mutation family), and the contract checker is shown to catch each kind of
breakage it exists for. The long run is ``python -m pixelview.testing.fuzz_render --cases 400``
(results in docs/robustness.md)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
from PIL import Image

from loader_util import MODELS
from pixelview.testing import fuzz_render as fz

CI_CASES = 8          # two per family: about 20 s on the 2-core development machine


def test_cases_are_reproducible_and_cover_every_family():
    a = fz.make_cases(MODELS, 40, seed=15)
    b = fz.make_cases(MODELS, 40, seed=15)
    assert [(c.source, c.edit, c.data) for c in a] == [(c.source, c.edit, c.data) for c in b]
    assert {c.family for c in a} == set(fz.FAMILIES)
    assert any(c.data != (MODELS / c.source).read_bytes() for c in a)


def test_short_fuzz_run_keeps_the_contract():
    cases = fz.make_cases(MODELS, CI_CASES, seed=15)
    outcomes = fz.run(cases, MODELS, fz.REPO, timeout=60.0, jobs=2)
    broken = [(o.case.index, o.case.source, o.case.edit, o.violations)
              for o in outcomes if not o.ok]
    assert not broken, broken
    assert {o.rc for o in outcomes} <= {0, 2}


def _outcome(rc, stderr, tmp_path, png=None):
    o = fz.Outcome(fz.Case(0, "text", "x.obj", "edit"), rc, 1.0, stderr=stderr)
    out = tmp_path / "out.png"
    if png is not None:
        Image.fromarray(png).save(out)
    fz.check_contract(o, out, tmp_path / "none.json", 30.0)
    return o.violations


def test_contract_checker_catches_each_breakage(tmp_path):
    varied = np.zeros((8, 8, 3), np.uint8)
    varied[2:5, 2:5] = 200
    blank = np.full((8, 8, 3), 30, np.uint8)
    assert _outcome(0, "", tmp_path, varied) == []
    assert _outcome(2, "pixelview: error: x.obj: nothing to render\n", tmp_path) == []
    assert "exit status 3" in _outcome(3, "pixelview: internal error: X\n", tmp_path)[0]
    assert any("not ours" in v for v in _outcome(
        0, "x.py:1: RuntimeWarning: overflow encountered in cast\n", tmp_path, varied))
    assert any("silent blank" in v for v in _outcome(0, "", tmp_path, blank))
    assert _outcome(0, "pixelview: warning: the frame shows nothing of the model (2 "
                       "triangles): only background\n", tmp_path, blank) == []
    (tmp_path / "out.png").write_bytes(b"\x89PNG broken")
    assert any("PNG does not open" in v for v in _outcome(0, "", tmp_path))
    assert "time limit" in _outcome(None, "", tmp_path)[0]


def test_audit_hook_reports_a_file_opened_outside_the_case_folder(tmp_path, cube_obj):
    """The child that runs each case: a model named outside its folder is reported."""
    case, outside = tmp_path / "case", tmp_path / "elsewhere"
    case.mkdir()
    outside.mkdir()
    (outside / "cube.obj").write_text(cube_obj)
    (case / "cube.obj").write_text(cube_obj)
    for model, expect in ((outside / "cube.obj", True), ("cube.obj", False)):
        report = tmp_path / "opened.json"
        r = subprocess.run([sys.executable, "-c", fz._CHILD, str(fz.REPO), str(case),
                            str(report), "render", str(model), "-o", "o.png", "--size",
                            "32x24"], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        opened = report.read_text()
        assert (str(outside / "cube.obj") in opened) is expect, opened


ANIMATION_CI_CASES = 4      # about 25 s on the 2-core development machine


def test_animation_cases_are_reproducible_and_edit_the_animation():
    """Issue 23 item 4: the animation family (pixelview/testing/fuzz_animation.py), seeded."""
    a = fz.make_animation_cases(MODELS, 30, seed=23)
    b = fz.make_animation_cases(MODELS, 30, seed=23)
    assert [(c.source, c.edit, c.data) for c in a] == [(c.source, c.edit, c.data) for c in b]
    assert all(c.command[0] == "sprites" and c.source.startswith("animated/") for c in a)
    words = " ".join(c.edit for c in a)
    for kind in ("joint", "chain", "sampler", "morph target", "made a child", "inverse bind"):
        assert kind in words, kind


def test_short_animation_fuzz_run_keeps_the_contract():
    cases = fz.make_animation_cases(MODELS, ANIMATION_CI_CASES, seed=23)
    outcomes = fz.run(cases, MODELS, fz.REPO, timeout=60.0, jobs=2)
    broken = [(o.case.index, o.case.source, o.case.edit, o.violations)
              for o in outcomes if not o.ok]
    assert not broken, broken
    assert {o.rc for o in outcomes} <= {0, 2}
