"""A pytest plugin: ``--fail-on-skip`` makes a run fail when a test is skipped that the allow
list does not name (issue 23 item 2: a test that skips because a package or the test data is
missing looks green and tests nothing). ``.ci/run`` turns it on; a plain ``make test`` lets
skips pass (``-rs`` lists them).

The allow list (``--skip-allowlist``, default ``tests/skip_allowlist.txt``): one node-id pattern
a line (``*`` matches anything, nothing else is special: ``tests/test_x.py::test_y[*]``), each with a comment saying why that skip is
allowed; blank lines and ``#`` comments ignored. Loaded by ``tests/conftest.py``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest


def pytest_addoption(parser):
    g = parser.getgroup("pixelview")
    g.addoption("--fail-on-skip", action="store_true",
                help="fail the run when a test is skipped that the allow list does not name")
    g.addoption("--skip-allowlist", default=None, metavar="FILE",
                help="node-id patterns of the skips allowed (default: tests/skip_allowlist.txt "
                "under the root directory)")


def allowed_patterns(path: Path) -> list:
    """The patterns of an allow-list file (each line's part before a ``#``), compiled."""
    if not path.is_file():
        return []
    lines = path.read_text(encoding="utf-8").splitlines()
    return [re.compile(".*".join(map(re.escape, p.split("*"))) + r"\Z")
            for p in (line.split("#", 1)[0].strip() for line in lines) if p]


class SkipGate:
    def __init__(self, config):
        opt = config.getoption("skip_allowlist")
        self.patterns = allowed_patterns(Path(opt) if opt else
                                         Path(config.rootpath) / "tests" / "skip_allowlist.txt")
        self.refused = []          # (node id, reason) of the skips the list does not name

    def pytest_runtest_logreport(self, report):
        if not report.skipped or hasattr(report, "wasxfail"):
            return
        if any(p.match(report.nodeid) for p in self.patterns):
            return
        lr = report.longrepr
        reason = lr[2] if isinstance(lr, tuple) else str(lr)
        self.refused.append((report.nodeid, reason.removeprefix("Skipped: ")))

    def pytest_sessionfinish(self, session, exitstatus):
        if self.refused and exitstatus == pytest.ExitCode.OK:
            session.exitstatus = pytest.ExitCode.TESTS_FAILED

    def pytest_terminal_summary(self, terminalreporter):
        if self.refused:
            terminalreporter.section("skipped, not on the allow list (--fail-on-skip)", red=True)
            for nodeid, reason in self.refused:
                terminalreporter.line(f"{nodeid}: {reason}")


def pytest_configure(config):
    if config.getoption("fail_on_skip"):
        config.pluginmanager.register(SkipGate(config), "pixelview-skipgate")
