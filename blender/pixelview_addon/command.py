"""The part of the add-on that knows nothing of Blender: where the ``pixelview`` executable is,
whether the output folder can be written, the command line of a bake, and the one line of a
failure. It imports no ``bpy``, so the repository's own tests import it directly
(tests/test_blender_addon.py) and check its command line against pixelview's parser.

The add-on never imports pixelview: it runs the installed command (the executable is an
add-on preference, found on PATH by default), so Blender's Python needs none of pixelview's
dependencies.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path


class BakeError(Exception):
    """A bake that cannot run or failed; ``str()`` is the one line for Blender's report area."""


# The per-object keys and their defaults: pixelview's ObjectParams (pixelview/params_objects.py). The
# add-on cannot import pixelview (Blender's Python lacks its dependencies), so they are listed
# here once for the add-on; tests/test_blender_addon.py asserts they equal ObjectParams'.
OBJECT_DEFAULTS = {
    "outline": True,
    "outline_color": (),
    "edges": True,
    "dither": True,
    "toon_bands": -1,
    "palette": "",
    "outer_lines": True,
    "inner_lines": True,
}

FORMATS = ("png", "aseprite", "godot", "godot3", "gif", "apng")

# pixelview's named styles (pixelview/styles.py: names()); the test holds them equal
STYLES = ("clean", "gameboy", "paper", "retro")


def find_executable(preference: str = "") -> str:
    """The pixelview command: the preference when set (a file, or a name looked up on PATH),
    else ``pixelview`` on PATH. Raises BakeError."""
    want = preference.strip() or "pixelview"
    if os.sep in want or (os.altsep and os.altsep in want):
        p = Path(want).expanduser()
        if p.is_file() and os.access(p, os.X_OK):
            return str(p)
        raise BakeError(f"pixelview executable not found at {p} (set it in the add-on's "
                        "preferences)")
    found = shutil.which(want)
    if not found:
        raise BakeError(f"pixelview executable '{want}' not found on PATH: install pixelview "
                        "(pipx install pixelview) or set its path in the add-on's preferences")
    return found


def check_output_folder(folder: str) -> tuple[Path, bool]:
    """The output folder, made when missing (its parent must exist); ``(path, made)``.
    Writability is tested with a probe file, removed at once. Raises BakeError."""
    if not folder.strip():
        raise BakeError("choose an output folder")
    p = Path(folder).expanduser()
    made = False
    if not p.exists():
        if not p.parent.is_dir():
            raise BakeError(f"output folder {p} does not exist, nor does its parent")
        try:
            p.mkdir()
        except OSError as e:
            raise BakeError(f"output folder {p} cannot be made: {e.strerror or e}") from None
        made = True
    if not p.is_dir():
        raise BakeError(f"output folder {p} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".pixelview-probe-", dir=p)
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        if made:
            p.rmdir()
        raise BakeError(f"output folder {p} cannot be written: {e.strerror or e}") from None
    return p, made


@dataclass
class BakeSettings:
    """What the panel sets, as plain values."""

    directions: int = 8
    size: int = 64
    fps: float = 12.0
    clips: list = field(default_factory=list)      # action names; [] = stills
    formats: list = field(default_factory=lambda: ["png"])
    style: str = ""             # a named style ('' = pixelview's sprite default)
    preset: str = ""            # a .json preset or pixelview PNG
    palette: str = ""
    pixel_size: int = 0         # 0 = the preset's / pixelview's default
    in_place: bool = False
    trim: bool = False
    extra: list = field(default_factory=list)      # any other pixelview sprites options


def sprites_argv(exe: str, model: str, sheet: str, s: BakeSettings) -> list[str]:
    """The ``pixelview sprites`` command line of a bake."""
    for c in s.clips:
        if "," in c:
            raise BakeError(f"action '{c}': a clip name with a comma cannot be named on "
                            "pixelview's command line; rename the action")
    bad = [f for f in s.formats if f not in FORMATS]
    if bad or not s.formats:
        raise BakeError(f"formats must be among {', '.join(FORMATS)}, not {bad or 'none'}")
    argv = [exe, "sprites", model, "-o", sheet, "--format", *s.formats,
            "--directions", str(s.directions), "--size", str(s.size)]
    if s.clips:
        argv += ["--clips", ",".join(s.clips), "--fps", f"{s.fps:g}"]
    else:
        argv += ["--clips", "none"]
    if s.style:
        if s.style not in STYLES:
            raise BakeError(f"unknown style {s.style!r} (known: {', '.join(STYLES)})")
        argv += ["--style", s.style]
    if s.preset.strip():
        argv += ["--preset", s.preset.strip()]
    if s.palette.strip():
        argv += ["--palette", s.palette.strip()]
    if s.pixel_size > 0:
        argv += ["--pixel-size", str(s.pixel_size)]
    if s.in_place:
        argv.append("--in-place")
    if s.trim:
        argv.append("--trim")
    return argv + list(s.extra)


def viewer_argv(exe: str, model: str) -> list[str]:
    """The live preview: pixelview's viewer following the exported file."""
    return [exe, model, "--watch"]


def error_line(stderr: str, returncode: int) -> str:
    """The one line of a failed run: pixelview's ``error:`` line, else its last line."""
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    for ln in reversed(lines):
        if ln.startswith("pixelview: error:") or ln.startswith("pixelview: internal error:"):
            return ln
    if lines:
        return f"pixelview failed ({returncode}): {lines[-1]}"
    return f"pixelview failed with exit status {returncode}"


def start_to(argv: list[str], stdout, stderr) -> subprocess.Popen:
    """Run ``argv`` with its output into the open files ``stdout`` and ``stderr`` (files, not
    pipes: nobody has to read them while it runs). Raises BakeError."""
    try:
        return subprocess.Popen(argv, stdout=stdout, stderr=stderr, stdin=subprocess.DEVNULL,
                                text=True)
    except OSError as e:
        raise BakeError(f"cannot run {argv[0]}: {e.strerror or e}") from None


def written(stdout: str) -> list[str]:
    """The files a pixelview run reports as written (its ``wrote A, B`` lines)."""
    out = []
    for ln in stdout.splitlines():
        if ln.startswith("wrote "):
            out += [w.strip().split(" (")[0] for w in ln[len("wrote "):].split(",")]
    return [w for w in out if w]
