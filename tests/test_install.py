"""The package installs like a tool (issue 22 item 3): the sdist and the wheel build, the wheel
carries the shaders and the bundled scene, and a fresh virtual environment renders a PNG with
the wheel's own ``pixelview`` command, from a folder that is not the repository.

``python -m build`` builds the sdist and then the wheel *from the sdist*, so a file the sdist
forgets is missing from the wheel and fails here. The fresh environment takes the dependencies
from the test's own environment (a ``.pth`` line naming its site-packages: what
``--system-site-packages`` does for a system Python, without a download) and pixelview itself
only from the wheel (``pip install --no-deps``); the test checks that the module it ran is the
wheel's. ``pipx install .`` / ``uv tool install .`` install the same wheel with its dependencies
from PyPI (README, "Install as a tool").
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import tarfile
import venv
import zipfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

REPO = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.slow


def _clean_env() -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    return env


@pytest.fixture(scope="module")
def dists(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("dist")
    # --no-isolation: hatchling and build come from the test extra (no download per run)
    r = subprocess.run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out),
                        str(REPO)], capture_output=True, text=True, env=_clean_env())
    assert r.returncode == 0, r.stderr[-2000:]
    wheels, sdists = list(out.glob("*.whl")), list(out.glob("*.tar.gz"))
    assert len(wheels) == 1 and len(sdists) == 1, list(out.iterdir())
    return {"wheel": wheels[0], "sdist": sdists[0]}


def _repo_files(folder: str) -> set[str]:
    root = REPO / folder
    return {p.relative_to(root).as_posix() for p in root.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts}


def test_wheel_and_sdist_carry_the_shaders_and_the_scene(dists):
    with zipfile.ZipFile(dists["wheel"]) as z:
        names = set(z.namelist())
    for folder in ("shaders", "assets"):
        inside = {n[len(f"pixelview/{folder}/"):] for n in names
                  if n.startswith(f"pixelview/{folder}/")}
        assert inside == _repo_files(folder), folder
    # and every file of the package itself (style presets, data beside the modules)
    inside = {n[len("pixelview/"):] for n in names if n.startswith("pixelview/")}
    missing = [f for f in _repo_files("pixelview") if not f.endswith(".pyc")
               and f not in inside]
    assert missing == []
    assert "pixelview/assets/default_scene.glb" in names
    assert any(n.endswith("entry_points.txt") for n in names)
    with tarfile.open(dists["sdist"]) as t:
        snames = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    for f in ("pyproject.toml", "README.md", "shaders/common/srgb.glsl",
              "assets/default_scene.glb", "pixelview/cli.py"):
        assert f in snames, f


@pytest.fixture(scope="module")
def fresh_venv(dists, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("venv") / "v"
    venv.EnvBuilder(with_pip=True).create(root)
    py = root / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # the dependencies: this environment's packages, after the new environment's own
    (Path(site) / "pixelview_test_deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index",
                        str(dists["wheel"])], capture_output=True, text=True, env=_clean_env())
    assert r.returncode == 0, r.stderr[-2000:]
    return root


def test_a_fresh_venv_renders_with_the_wheels_command(fresh_venv, tmp_path):
    exe = fresh_venv / "bin" / "pixelview"
    assert exe.is_file()
    env = _clean_env()
    where = subprocess.run(
        [str(fresh_venv / "bin" / "python"), "-c",
         "import pixelview, pixelview.gpu.shaders as s, pixelview.scene.default as d; "
         "print(pixelview.__file__); print(s.shader_dir()); print(d.default_scene_path())"],
        capture_output=True, text=True, cwd=tmp_path, env=env, check=True).stdout.split("\n")
    for line in where[:3]:      # the module, its shaders and its scene: all the wheel's
        assert Path(line).resolve().is_relative_to(fresh_venv.resolve()), line
    out = tmp_path / "scene.png"
    r = subprocess.run([str(exe), "render", where[2], "-o", str(out), "--size", "96x64"],
                       capture_output=True, text=True, cwd=tmp_path, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    img = np.asarray(Image.open(out))
    assert img.shape[:2] == (64, 96)
    # the scene is drawn: more than the background's colour, and outline-dark blocks
    colours = np.unique(img.reshape(-1, img.shape[2]), axis=0)
    assert len(colours) > 4
    r = subprocess.run([str(exe), "--version"], capture_output=True, text=True, cwd=tmp_path,
                       env=env)
    assert r.returncode == 0 and r.stdout.startswith("pixelview ")
