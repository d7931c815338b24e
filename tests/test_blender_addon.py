"""The Blender add-on (blender/pixelview_addon, issue 22 item 1) in a real, headless Blender.

One Blender run (tests/blender_driver.py) installs the add-on's zip into a temporary user folder
(BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG), builds a two-bone armature with a skinned box and
two actions, and bakes: the good case and each bad input. The test then checks the sheet's tags
and frames against the actions, the per-object settings in the exported extras, and the goal:
the sheet baked from Blender equals, byte for byte, ``pixelview sprites`` run here on the same
exported file. The scene is tiny (32 px, 2 directions, 8 fps): Blender starts slowly on two
cores. Debian's ``blender`` and ``python3-numpy`` (its glTF exporter) come from
scripts/setup-system.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pytest
from PIL import Image

from pixelview.params import ChainParams
from pixelview.params_objects import ObjectParams
from pixelview import styles
from pixelview.params_cli import params_from_args
from pixelview.scene.readers.load import load_scene
from pixelview.sprites.cli import build_parser

REPO = Path(__file__).resolve().parent.parent
DRIVER = Path(__file__).resolve().parent / "blender_driver.py"
PIXELVIEW = Path(sys.executable).parent / "pixelview"      # this environment's command
pytestmark = pytest.mark.slow


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod         # dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


# the add-on's Blender-free half, imported as a plain module
command = _load("pixelview_addon_command", REPO / "blender" / "pixelview_addon" / "command.py")
zip_addon = _load("pixelview_zip_addon", REPO / "blender" / "zip_addon.py")

BASE = {"directions": 2, "size": 32, "fps": 8.0, "formats": ["png", "aseprite"],
        "keep_export": True, "sheet_name": "hero", "palette": "", "trim": False}


def blender_command() -> list[str]:
    exe = shutil.which("blender")
    assert exe, "Debian's blender is not installed: run scripts/setup-system"
    return [exe, "-b", "--factory-startup", "--python", str(DRIVER), "--"]


def run_blender(argv: list[str], cases: list[dict], tmp: Path, display: str) -> dict:
    """Run the driver with ``cases``; its results by case name, and the temp folder it used."""
    job = tmp / "job.json"
    job.write_text(json.dumps({"zip": str(zip_addon.make_zip(tmp / "pixelview_addon.zip")),
                               "cases": cases}))
    for d in ("user_scripts", "user_config", "tmp"):
        (tmp / d).mkdir()
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(tmp / "user_scripts"),
               BLENDER_USER_CONFIG=str(tmp / "user_config"), TMPDIR=str(tmp / "tmp"),
               PATH=f"{PIXELVIEW.parent}{os.pathsep}{os.environ.get('PATH', '')}",
               DISPLAY=display)       # the live preview's viewer
    r = subprocess.run(argv + [str(job)], capture_output=True, text=True, env=env, timeout=600,
                       cwd=tmp)
    results = {}
    for line in r.stdout.splitlines():
        if line.startswith("PVRESULT "):
            d = json.loads(line[len("PVRESULT "):])
            results[d["case"]] = d
    assert r.returncode == 0 and len(results) == len(cases) + 3, \
        (r.returncode, r.stdout[-3000:], r.stderr[-3000:])
    return results


def bake_cases(tmp: Path) -> list[dict]:
    def case(name, select, executable="", **settings):
        s = dict(BASE, output_folder=str(tmp / f"out_{name}"))
        s.update(settings)
        return {"name": name, "select": select, "executable": executable, "settings": s}

    return [
        case("bake", ["Rig"]),                            # pixelview found on PATH
        case("no_mesh", ["Lonely"]),
        case("no_actions", ["Still"]),
        case("no_executable", ["Rig"], executable=str(tmp / "no-such" / "pixelview")),
        case("unwritable", ["Rig"], output_folder="/proc/self"),
        case("no_parent", ["Rig"], output_folder=str(tmp / "missing" / "deeper")),
        case("pixelview_fails", ["Body"], executable=str(PIXELVIEW), palette="no-such-palette"),
        {"name": "live", "live": True, "select": ["Rig"], "executable": str(PIXELVIEW),
         "blend": str(tmp / "scene.blend")},
    ]


# the Blenders the add-on is tested in: Debian's blender (the oldest supported) and the newest
# bpy wheel on PyPI that installs for this Python (make test puts it in .venv-bpy)
BPY_PYTHON = REPO / ".venv-bpy" / "bin" / "python"
RUNNERS = {"blender-3.4": (3, 4), "bpy-5.0": (5, 0)}


def runner_command(name: str) -> list[str]:
    if name == "blender-3.4":
        return blender_command()
    assert BPY_PYTHON.is_file(), "no .venv-bpy: run make bpy (the bpy wheel from PyPI)"
    return [str(BPY_PYTHON), str(DRIVER)]


@pytest.fixture(scope="module", params=sorted(RUNNERS))
def blender_run(request, tmp_path_factory, x_display):
    tmp = tmp_path_factory.mktemp(request.param)
    cases = bake_cases(tmp)
    res = run_blender(runner_command(request.param), cases, tmp, x_display)
    assert tuple(res["version"]["version"][:2]) == RUNNERS[request.param]
    return tmp, cases, res


def check_installed(tmp: Path, res: dict) -> None:
    assert res["installed"]["modules"] == ["pixelview_addon"]
    # installed where the test pointed Blender's user folder, from the zip
    assert Path(res["installed"]["path"]).is_relative_to(tmp / "user_scripts")


def check_bake(tmp: Path, res: dict) -> None:
    scene, bake = res["scene"], res["bake"]
    # the settings operator offers every per-object key pixelview reads
    assert set(command.OBJECT_DEFAULTS) <= set(scene["settings_operator"])
    assert bake["error"] is None and bake["result"] == ["FINISHED"]
    out = tmp / "out_bake"
    assert sorted(p.name for p in out.iterdir()) == ["hero.aseprite", "hero.glb", "hero.json",
                                                     "hero.png"]
    atlas = json.loads((out / "hero.json").read_text())
    fps = 8.0
    want = {name: round((end - start) / scene["fps"] * fps)
            for name, (start, end) in scene["actions"].items()}
    tags = atlas["meta"]["frameTags"]
    by_clip: dict[str, list[int]] = {}
    for t in tags:
        by_clip.setdefault(t["name"].split(" ")[0], []).append(t["to"] - t["from"] + 1)
    assert by_clip == {name: [n, n] for name, n in want.items()}      # 2 directions each
    assert len(atlas["frames"]) == 2 * sum(want.values())
    assert {c["name"]: c["frames"] for c in atlas["meta"]["pixelview"]["clips"]} == want
    for f in atlas["frames"].values():
        assert f["duration"] > 0 and f["sourceSize"] == {"w": 32, "h": 32}
    # the per-object settings set with the add-on's operator reach pixelview through extras
    s = load_scene(out / "hero.glb")
    assert [i.settings for i in s.items] == [{"outline": False, "toon_bands": 3}]
    assert not s.warnings
    # the goal: the same exported file through the command here gives the same bytes
    argv = json.loads(bake["command"])
    assert argv[0] == str(PIXELVIEW) and argv[1] == "sprites"
    cli = tmp / "cli"
    cli.mkdir()
    argv[2] = str(out / "hero.glb")
    argv[argv.index("-o") + 1] = str(cli / "hero.png")
    r = subprocess.run(argv, capture_output=True, text=True, cwd=tmp)
    assert r.returncode == 0, r.stderr
    for name in ("hero.png", "hero.json", "hero.aseprite"):
        assert (cli / name).read_bytes() == (out / name).read_bytes(), name


def check_bad_input(tmp: Path, res: dict, cases: list[dict]) -> None:
    want = {"no_mesh": "no mesh among the selected objects",
            "no_actions": "armature 'Still' has no actions",
            "no_executable": "pixelview executable not found",
            "unwritable": "output folder /proc/self cannot be written",
            "no_parent": "does not exist, nor does its parent",
            "pixelview_fails": "pixelview: error:"}
    for c in cases[1:]:
        if c.get("live"):
            continue
        r = res[c["name"]]
        assert r["result"] == ["CANCELLED"], r
        err = r["error"]
        assert err.startswith("Error: ") and "\n" not in err and want[c["name"]] in err, err
        folder = Path(c["settings"]["output_folder"])
        if folder.is_relative_to(tmp):           # nothing written: not even the folder
            assert not folder.exists(), folder
    assert "palette" in res["pixelview_fails"]["error"]
    assert list((tmp / "tmp").iterdir()) == []       # no exported file left behind


def check_live(res: dict) -> None:
    r = res["live"]
    assert r["error"] is None and r["running"] and r["still_running"], r
    assert r["argv"] == [str(PIXELVIEW), r["path"], "--watch"]
    # each save exported a whole new file, renamed over the one the viewer watches
    assert all(a != b for a, b in zip(r["inodes"], r["inodes"][1:])), r["inodes"]
    assert r["stopped"] and r["folder_gone"]


def test_blender_addon_live_preview_follows_saves(blender_run):
    check_live(blender_run[2])


def test_blender_addon_bakes_in_blender(blender_run):
    tmp, cases, res = blender_run
    check_installed(tmp, res)
    check_bake(tmp, res)


def test_blender_addon_bad_input_is_one_line_and_nothing_written(blender_run):
    tmp, cases, res = blender_run
    check_bad_input(tmp, res, cases)


def test_addon_styles_are_pixelviews():
    assert command.STYLES == styles.names()


def test_addon_object_keys_are_pixelviews():
    d = ObjectParams()
    assert command.OBJECT_DEFAULTS == {f.name: getattr(d, f.name) for f in fields(d)}


def test_addon_command_line_is_pixelviews(tmp_path):
    s = command.BakeSettings(directions=4, size=48, fps=10.0, clips=["Walk", "Run"],
                             formats=["png", "godot"], style="retro", preset="", palette="pico8",
                             pixel_size=3, in_place=True, trim=True,
                             extra=["--outline-width", "2"])
    argv = command.sprites_argv("pixelview", "m.glb", "out/s.png", s)
    a = build_parser().parse_args(argv[2:])
    assert (a.input, a.output, a.format, a.trim, a.style) == \
        ("m.glb", "out/s.png", ["png", "godot"], True, "retro")
    p = params_from_args(a, ChainParams())
    assert (p.sprites.directions, p.sprites.sprite_size, p.sprites.clips, p.sprites.fps,
            p.sprites.in_place) == (4, 48, "Walk,Run", 10.0, True)
    assert (p.dither.palette, p.pixelate.pixel_size, p.pixelate.outline_width) == ("pico8", 3, 2)
    stills = command.sprites_argv("pixelview", "m.glb", "s.png", command.BakeSettings())
    assert params_from_args(build_parser().parse_args(stills[2:]),
                            ChainParams()).sprites.clips == "none"
    with pytest.raises(command.BakeError):
        command.sprites_argv("pixelview", "m.glb", "s.png", command.BakeSettings(clips=["a,b"]))
    assert command.error_line("pixelview: warning: x\npixelview: error: bad\n", 2) == \
        "pixelview: error: bad"


def test_blender_addon_panels_draw_in_blenders_window(tmp_path, x_display):
    # Blender with its window on the tests' display (3.4; the bpy module has no window): the
    # sidebar drawn with both panels, each draw ran to its end, no Python error on stderr
    shot = tmp_path / "sidebar.png"
    job = tmp_path / "job.json"
    out = tmp_path / "out"
    job.write_text(json.dumps({"zip": str(zip_addon.make_zip(tmp_path / "addon.zip")),
                               "screenshot": str(shot),
                               "bake": dict(BASE, output_folder=str(out), keep_export=False)}))
    for d in ("user_scripts", "user_config", "tmp"):
        (tmp_path / d).mkdir()
    env = dict(os.environ, BLENDER_USER_SCRIPTS=str(tmp_path / "user_scripts"),
               BLENDER_USER_CONFIG=str(tmp_path / "user_config"), TMPDIR=str(tmp_path / "tmp"),
               DISPLAY=x_display,
               PATH=f"{PIXELVIEW.parent}{os.pathsep}{os.environ.get('PATH', '')}")
    r = subprocess.run([shutil.which("blender"), "--factory-startup", "--python",
                        str(DRIVER.parent / "blender_gui_driver.py"), "--", str(job)],
                       capture_output=True, text=True, env=env, timeout=900, cwd=tmp_path)
    lines = [json.loads(x[len("PVRESULT "):]) for x in r.stdout.splitlines()
             if x.startswith("PVRESULT ")]
    gui = [x for x in lines if x["case"] == "gui"]
    assert gui and gui[0]["drawn"] == ["PIXELVIEW_PT_object", "PIXELVIEW_PT_sprites"], \
        (r.stdout[-2000:], r.stderr[-2000:])
    assert "Traceback" not in r.stderr + r.stdout, r.stderr[-2000:]
    assert Image.open(shot).size[0] > 0
    # the button's modal bake: running after invoke, then finished with the sheet written
    modal = [x for x in lines if x["case"] == "modal"][0]
    assert modal["started"] == ["RUNNING_MODAL"] and modal["command"], modal
    # Blender's report area: the bake's summary, then the refused bake's one line (pixelview's
    # own error, an unknown palette), and nothing more written
    assert modal["started_bad"] == ["RUNNING_MODAL"]
    rep = modal["reports"]
    assert any(f"pixelview: 3 files in {out}" in x for x in rep), rep
    assert [x for x in rep if "pixelview: error:" in x] == \
        [x for x in rep if x.startswith("pixelview: error: unknown palette 'no-such-palette'")]
    assert len([x for x in rep if "pixelview: error:" in x]) == 1, rep
    assert sorted(p.name for p in out.iterdir()) == ["hero.aseprite", "hero.json", "hero.png"]
