"""Fuzzing ``pixelview render`` end to end: mutated copies of real models, one process per case,
the output contract checked per case.

    python -m pixelview.testing.fuzz_render --cases 400            # the long run (~15 min)
    python -m pixelview.testing.fuzz_render --cases 400 --doc docs/robustness.md

Cases come from a fixed seed (``--seed``), so a run is reproducible. Mutation families
(pixelview/testing/fuzz_mutators.py):

- ``byteflip``: 1 to 8 random bytes of the file replaced;
- ``truncate``: the file cut at a random point;
- ``gltf``: structure-aware edits of the glTF JSON (also inside a GLB): a number made huge,
  negative, zero or NaN-like, a key deleted, a value of the wrong type, a node's translation
  pushed to 1e20, an accessor count inflated, one mesh instanced on up to 20,000 nodes;
- ``text``: OBJ / ASCII PLY / ASCII STL token edits: a number respelt (1e20, 3.4e38, an MSVC
  ``1.#IND``, a run of 100,000 digits, ``nan``), a line dropped or repeated, a face with bad
  indices, a garbage line; binary PLY / STL header counts changed.

Each case runs in its own temporary folder (the model, and the files of its folder that it may
reference, copied there) as ``python -m pixelview render MODEL -o OUT.png --size 96x64`` under a
time limit (``--timeout``). The contract, checked per case:

1. exit status 0 or 2 (nothing else: no crash, no internal error);
2. stderr holds only ``pixelview:`` lines (no traceback, no numpy RuntimeWarning);
3. exit 0 leaves a PNG that opens, and a PNG of one colour comes with a warning saying the
   frame shows nothing of the model (no silent blank image);
4. no file outside the case folder is opened, other than the Python installation, pixelview's
   own code and shaders, and system folders (checked by a Python audit hook in the process);
5. the case ends within the time limit.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..image_files import pil
from . import fuzz_animation
from .fuzz_mutators import MUTATORS, mutate_gltf
from .testdata import models_dir

REPO = Path(__file__).resolve().parents[2]
FAMILIES = ("byteflip", "truncate", "gltf", "text")
#: Corpus files used as seeds (relative to the models folder); missing ones are skipped.
SEEDS = ("BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Embedded/BoxTextured.gltf",
         "CesiumMilkTruck.glb", "Box_Draco.glb", "BoxWithInfinites.glb", "mode5.gltf",
         "SimpleSparseAccessor/SimpleSparseAccessor.gltf", "one_face_mirror/"
         "one_face_123_mirror.gltf", "switzerland_0_0_0/0.gltf", "spot.obj",
         "tinyobjloader/cornell_box.obj", "tinyobjloader/test-nan.obj", "polygonfaces.obj",
         "box_UTF16BE.obj", "mat_test/mat_test.obj", "non_manifold_wrap.obj", "bunny.ply",
         "Spider_ascii.stl")
_CHILD = r"""
import atexit, json, os, sys
code, case_dir, report = sys.argv[1], sys.argv[2], sys.argv[3]
sys.path.insert(0, code)
allowed = [os.path.realpath(p) + os.sep for p in
           {case_dir, code, sys.prefix, sys.base_prefix, sys.exec_prefix}]
allowed += [os.path.realpath(p) + os.sep for p in sys.path if p and os.path.isdir(p)]
allowed += ["/usr/", "/etc/", "/dev/", "/proc/", "/sys/", "/lib/", "/lib64/", "/var/cache/"]
seen = []
out = open(report, "w")
def hook(event, args):
    if event in ("open", "os.listdir", "os.scandir") and args and isinstance(args[0], (str, bytes)):
        p = args[0].decode(errors="replace") if isinstance(args[0], bytes) else args[0]
        full = os.path.abspath(os.path.join(case_dir, p)) if not os.path.isabs(p) else p
        full = os.path.normpath(full)
        if not any((full + os.sep).startswith(a) or full + os.sep == a for a in allowed):
            if full not in seen and len(seen) < 20:
                seen.append(full)
def done():
    out.write(json.dumps(seen)); out.close()
atexit.register(done)
sys.addaudithook(hook)
os.chdir(case_dir)
from pixelview.cli import main
sys.argv = ["pixelview"] + sys.argv[4:]
raise SystemExit(main())
"""


@dataclass
class Case:
    index: int
    family: str
    source: str
    edit: str
    data: bytes = b""
    name: str = ""
    #: the command and the arguments after ``MODEL -o OUT`` (the animation family: sprites)
    command: tuple = ("render",)


@dataclass
class Outcome:
    case: Case
    rc: int | None
    seconds: float
    violations: list = field(default_factory=list)
    stderr: str = ""

    @property
    def ok(self) -> bool:
        return not self.violations


# -- making cases ---------------------------------------------------------------------------

def seed_files(models: Path) -> list[Path]:
    found = [models / s for s in SEEDS if (models / s).is_file()]
    return found


def make_cases(models: Path, count: int, seed: int) -> list[Case]:
    rnd = random.Random(seed)
    seeds = seed_files(models)
    if not seeds:
        raise SystemExit(f"no seed models under {models}")
    raw = {p: p.read_bytes() for p in seeds}
    cases = []
    for i in range(count):
        fam = FAMILIES[i % len(FAMILIES)]
        src = rnd.choice(seeds)
        data = raw[src]
        if fam == "gltf" and src.suffix not in (".gltf", ".glb"):
            src = rnd.choice([p for p in seeds if p.suffix in (".gltf", ".glb")] or seeds)
            data = raw[src]
        if fam == "text" and src.suffix not in (".obj", ".ply", ".stl"):
            src = rnd.choice([p for p in seeds if p.suffix in (".obj", ".ply", ".stl")] or seeds)
            data = raw[src]
        new, edit = MUTATORS[fam](rnd, data, src.suffix)
        cases.append(Case(i, fam, str(src.relative_to(models)), edit, new, src.name))
    return cases


def make_animation_cases(models: Path, count: int, seed: int) -> list[Case]:
    """Cases of the animation family (:mod:`.fuzz_animation`): glTF edits of the animated
    seeds, each run through ``pixelview sprites``."""
    rnd = random.Random(seed)
    seeds = [models / s for s in fuzz_animation.SEEDS if (models / s).is_file()]
    if not seeds:
        raise SystemExit(f"no animated seed models under {models}")
    cases = []
    for i in range(count):
        src = rnd.choice(seeds)
        new, edit = mutate_gltf(rnd, src.read_bytes(), src.suffix, fuzz_animation.animation_edit)
        cases.append(Case(i, "animation", str(src.relative_to(models)), edit, new, src.name,
                          ("sprites", *fuzz_animation.SPRITES_ARGS)))
    return cases



def run_case(case: Case, models: Path, work: Path, code: Path, timeout: float,
             size: str = "96x64") -> Outcome:
    folder = work / f"case{case.index:04d}"
    src = models / case.source
    if folder.exists():
        shutil.rmtree(folder)
    if src.parent != models:     # a model in its own folder may reference the files beside it
        shutil.copytree(src.parent, folder)
    else:
        folder.mkdir(parents=True)
    model = folder / case.name
    model.write_bytes(case.data)
    out, report = folder / "out.png", folder / "opened.json"
    env = dict(os.environ)
    env.pop("PIXELVIEW_DEBUG", None)
    tail = ["--size", size] if case.command == ("render",) else list(case.command[1:])
    cmd = [sys.executable, "-c", _CHILD, str(code), str(folder), str(report),
           case.command[0], case.name, "-o", out.name, *tail]
    t0 = time.perf_counter()
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                           errors="replace")
        rc, stderr = r.returncode, r.stderr
    except subprocess.TimeoutExpired as e:
        rc, stderr = None, (e.stderr or b"").decode(errors="replace") if isinstance(
            e.stderr, bytes) else (e.stderr or "")
    took = time.perf_counter() - t0
    o = Outcome(case, rc, took, stderr=stderr)
    check_contract(o, out, report, timeout)
    shutil.rmtree(folder, ignore_errors=True)
    return o


def check_contract(o: Outcome, out: Path, report: Path, timeout: float) -> None:
    v = o.violations
    if o.rc is None:
        v.append(f"time limit: still running after {timeout:g} s")
        return
    if o.rc not in (0, 2):
        v.append(f"exit status {o.rc}")
    lines = o.stderr.strip().splitlines()
    bad = [ln for ln in lines if not ln.startswith("pixelview: ")]
    if bad:
        v.append(f"stderr line not ours: {bad[0][:120]!r}")
    if any(ln.startswith("pixelview: internal error") for ln in lines):
        v.append("internal error: " + next(ln for ln in lines if "internal error" in ln)[:160])
    if o.rc == 0:
        try:
            Image = pil()[0]
            with Image.open(out) as im:
                im.load()
                px = np.asarray(im.convert("RGBA"))
            if (px == px[0, 0]).all() and not any("shows nothing" in ln for ln in lines):
                v.append("silent blank image: one colour, no warning")
        except Exception as e:  # noqa: BLE001 - reported as a violation
            v.append(f"PNG does not open ({type(e).__name__}: {e})")
    try:
        opened = json.loads(report.read_text())
    except (OSError, ValueError):
        opened = []
    if opened:
        v.append(f"opened outside the model folder: {', '.join(opened[:3])}")


def run(cases: list[Case], models: Path, code: Path, timeout: float, jobs: int,
        progress=None) -> list[Outcome]:
    with tempfile.TemporaryDirectory(prefix="pixelview-fuzz-") as tmp:
        work = Path(tmp)
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            futs = [pool.submit(run_case, c, models, work, code, timeout) for c in cases]
            out = []
            for f in futs:
                out.append(f.result())
                if progress:
                    progress(out[-1])
    return out


# -- reporting ------------------------------------------------------------------------------

def summary(outcomes: list[Outcome], seed: int, timeout: float, code: Path) -> str:
    rows = []
    for fam in FAMILIES + ("animation",):
        sel = [o for o in outcomes if o.case.family == fam]
        if not sel:
            continue
        rows.append(f"| {fam} | {len(sel)} | {sum(o.rc == 0 for o in sel)} | "
                    f"{sum(o.rc == 2 for o in sel)} | {sum(not o.ok for o in sel)} | "
                    f"{max(o.seconds for o in sel):.1f} s |")
    bad = [o for o in outcomes if not o.ok]
    total = sum(o.seconds for o in outcomes)
    text = [f"{len(outcomes)} cases, seed {seed}, time limit {timeout:g} s per case, "
            f"{total:.0f} s of case time; code under test: `{code}`.", "",
            "| family | cases | rendered (exit 0) | refused (exit 2) | contract broken | "
            "slowest |", "|---|---|---|---|---|---|", *rows, ""]
    if bad:
        text.append("Cases that broke the contract:")
        text.append("")
        for o in bad[:40]:
            text.append(f"- case {o.case.index} ({o.case.family}, `{o.case.source}`, "
                        f"{o.case.edit[:80]}): {'; '.join(o.violations)[:200]}")
    else:
        text.append("No case broke the contract.")
    return "\n".join(text) + "\n"


BEGIN, END = "<!-- fuzz_render results: begin -->", "<!-- fuzz_render results: end -->"


def write_doc(doc: Path, text: str) -> None:
    """Replace the results block of ``doc`` (between the BEGIN/END markers)."""
    old = doc.read_text()
    if BEGIN in old and END in old:
        head, rest = old.split(BEGIN, 1)
        tail = rest.split(END, 1)[1]
        doc.write_text(f"{head}{BEGIN}\n{text}{END}{tail}")
    else:
        doc.write_text(f"{old.rstrip()}\n\n{BEGIN}\n{text}{END}\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pixelview.testing.fuzz_render",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=int, default=400)
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--timeout", type=float, default=60.0,
                    help="seconds per case (wall clock; a loaded 2-core machine needs 17 s "
                    "for the slowest valid case)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--models", type=Path, default=models_dir(),
                    help="the model corpus (default: ../shared/testdata beside the repository "
                    "or $PIXELVIEW_TESTDATA)")
    ap.add_argument("--code", type=Path, default=REPO,
                    help="the repository whose pixelview is tested (default: this one)")
    ap.add_argument("--doc", type=Path, help="write the summary into this markdown file")
    ap.add_argument("--animation", action="store_true",
                    help="the animation family (pixelview.testing.fuzz_animation) instead")
    args = ap.parse_args(argv)
    cases = (make_animation_cases if args.animation else make_cases)(
        args.models, args.cases, args.seed)

    def progress(o: Outcome) -> None:
        mark = "ok" if o.ok else "BROKEN: " + "; ".join(o.violations)
        print(f"[{o.case.index:4d}] {o.case.family:8s} {o.case.source[:34]:34s} rc={o.rc} "
              f"{o.seconds:5.1f}s {mark[:150]}", flush=True)

    outcomes = run(cases, args.models, args.code.resolve(), args.timeout, args.jobs, progress)
    text = summary(outcomes, args.seed, args.timeout, args.code)
    print(text)
    if args.doc:
        write_doc(args.doc, text)
    return 0 if all(o.ok for o in outcomes) else 1


if __name__ == "__main__":
    raise SystemExit(main())
