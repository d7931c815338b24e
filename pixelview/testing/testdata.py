"""Where the shared test data is (the real model corpus, not part of the repository).

``$PIXELVIEW_TESTDATA`` when set: the test-data folder (the one holding ``models/``), or the
models folder itself (the meaning it had first: a folder without ``models/`` inside is taken as
that). Otherwise ``../shared/testdata`` beside the repository this package runs from. No absolute
path of a machine is written here or anywhere else in the package, the tests or the scripts
(``tests/test_no_machine_paths.py``)."""

from __future__ import annotations

import os
from pathlib import Path

ENV = "PIXELVIEW_TESTDATA"
#: the repository this package runs from (``pixelview/testing/testdata.py`` -> its root)
REPO = Path(__file__).resolve().parents[2]


def models_dir() -> Path:
    """The model corpus (``<test data>/models``, see its ``SOURCES.md``); it need not exist:
    callers check what they use."""
    env = os.environ.get(ENV)
    if env:
        root = Path(env).expanduser()
        return root / "models" if (root / "models").is_dir() else root
    return REPO.parent / "shared" / "testdata" / "models"
