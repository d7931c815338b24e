"""No absolute path of a machine in the package, the tests, the scripts or the build (issue 23
item 5): the shared test data is found by ``pixelview.testing.testdata.models_dir``
(``../shared/testdata`` beside the repository, or ``$PIXELVIEW_TESTDATA``)."""

from __future__ import annotations

import re
from pathlib import Path

from pixelview.testing import testdata

ROOT = Path(__file__).resolve().parents[1]
#: a path that starts at the root of a file system in one of the places a machine keeps its
#: own files (a home, a work or data mount, a scratch or temporary folder), in code or prose;
#: system folders (/usr, /etc, /proc) are the same on every machine and allowed
MACHINE_PATH = re.compile(
    r"(?<![\w.~$/-])/(?:work|home|root|Users|mnt|media|opt|srv|tmp|data|scratch|shared)/")
WHERE = ("pixelview", "tests", "scripts", ".ci")
FILES = ("Makefile", "pyproject.toml")


def _files():
    for top in WHERE:
        for p in sorted((ROOT / top).rglob("*")):
            if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".png", ".npy") \
                    and p != Path(__file__).resolve():           # its examples below
                yield p
    for name in FILES:
        yield ROOT / name


def test_no_machine_paths():
    found = []
    for p in _files():
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if MACHINE_PATH.search(line):
                found.append(f"{p.relative_to(ROOT)}:{n}: {line.strip()}")
    assert found == []


def test_the_pattern_finds_what_it_is_for():
    for bad in ('MODELS = Path("/work/shared/testdata/models")', "open('/home/me/x.glb')",
                "flock -x /tmp/pv.lock python", "root = '/mnt/data/models'"):
        assert MACHINE_PATH.search(bad), bad
    for fine in ("../shared/testdata", "docs/robustness.md", "$TMPDIR/x", "a/tmp/b",
                 "~/work/x", "https://example.org/data/x", "1/tmp"):
        assert not MACHINE_PATH.search(fine), fine


def test_models_dir_beside_the_repository_or_the_variable(monkeypatch, tmp_path):
    monkeypatch.delenv(testdata.ENV, raising=False)
    assert testdata.models_dir() == ROOT.parent / "shared" / "testdata" / "models"
    monkeypatch.setenv(testdata.ENV, str(tmp_path))          # a folder without models/
    assert testdata.models_dir() == tmp_path
    (tmp_path / "models").mkdir()                            # the test-data folder
    assert testdata.models_dir() == tmp_path / "models"
