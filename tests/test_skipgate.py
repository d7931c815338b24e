"""``--fail-on-skip`` (pixelview/testing/skipgate.py, used by .ci/run): a skip the allow list does
not name fails the run and is named; one it names passes."""

from __future__ import annotations

import subprocess
import sys

TESTS = '''
import pytest

def test_runs():
    pass

def test_needs_a_tool():
    pytest.skip("the tool is not installed")

@pytest.mark.parametrize("n", [1, 2])
def test_gpu_only(n):
    pytest.skip("no GPU")

@pytest.mark.xfail(reason="known")
def test_known_failure():
    assert False
'''


def _run(tmp_path, *args):
    (tmp_path / "test_some.py").write_text(TESTS)
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           "-p", "pixelview.testing.skipgate", "--rootdir", str(tmp_path),
                           str(tmp_path / "test_some.py"), *args],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)


def test_a_skip_off_the_list_fails_the_run(tmp_path):
    allow = tmp_path / "allow.txt"
    allow.write_text("# the GPU tests need a GPU\ntest_some.py::test_gpu_only[*]  # no GPU here\n")
    r = _run(tmp_path, "--fail-on-skip", "--skip-allowlist", str(allow))
    assert r.returncode == 1, r.stdout
    assert "test_some.py::test_needs_a_tool: the tool is not installed" in r.stdout
    assert "test_gpu_only" not in r.stdout.split("allow list")[-1]
    assert "test_known_failure" not in r.stdout.split("allow list")[-1]     # xfail is no skip


def test_skips_on_the_list_pass(tmp_path):
    allow = tmp_path / "allow.txt"
    allow.write_text("test_some.py::test_gpu_only[*]\ntest_some.py::test_needs_a_tool  # why\n")
    r = _run(tmp_path, "--fail-on-skip", "--skip-allowlist", str(allow))
    assert r.returncode == 0 and "3 skipped" in r.stdout, r.stdout
