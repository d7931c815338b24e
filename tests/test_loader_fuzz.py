"""Fuzzing load_scene: mutated glTF JSON, truncated / bit-flipped GLB, OBJ, MTL, PNG, PLY and STL
built from the real corpus. Only LoadError (or a valid Scene) may come out: no other exception,
no crash, no hang.

Seeded and bounded: the cases are generated here, then loaded one after another by a worker
process that reports each outcome on a pipe. A case that does not finish within PER_CASE_S, or
that kills the worker (a segfault in a C decoder), fails the test and the worker is restarted
for the remaining cases. PIXELVIEW_FUZZ_SCALE (default 4: about 2000 cases, ~15 s) scales
the number of cases.
"""

from __future__ import annotations

import json
import os
import random
import selectors
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from loader_util import MODELS, read_glb, write_glb

SEED = 20240611
PER_CASE_S = 20.0
SCALE = float(os.environ.get("PIXELVIEW_FUZZ_SCALE", "4"))
ROOT = Path(__file__).resolve().parent.parent

WORKER = textwrap.dedent("""
    import re, sys, traceback
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    from pixelview.errors import LoadError
    from pixelview.scene.readers.load import load_scene

    def check(s):
        assert s.items
        for it in s.items:
            n = it.positions.shape[0]
            assert it.positions.dtype == np.float32 and it.positions.shape == (n, 3)
            assert it.normals.shape == (n, 3) and it.indices.dtype == np.uint32
            assert it.indices.ndim == 2 and it.indices.shape[1] == 3
            assert int(it.indices.max()) < n
            assert np.isfinite(it.positions).all() and np.isfinite(it.normals).all()
            assert np.isfinite(it.transform).all()
            for w in s.warnings:
                assert "\\n" not in w
        if any(it.deforms for it in s.items):      # posed vertices stay finite
            from pixelview.scene.animation import deform, pose
            for a in list(range(len(s.animations)))[:3] or [None]:
                d = 0.0 if a is None else s.animations[a].duration
                for t in (0.0, 0.5 * d, d):
                    for it in pose(s, a, t).items:
                        assert np.isfinite(deform(it)).all()
                        if it.joint_matrices is not None:
                            assert np.isfinite(it.joint_matrices).all()

    print("READY", flush=True)
    for line in sys.stdin:
        idx, path = line.rstrip("\\n").split("\\t", 1)
        print("START", idx, flush=True)
        try:
            s = load_scene(path)
            check(s)
            out = "OK"
        except LoadError as e:
            msg = str(e)
            if "\\n" in msg or not msg.split(": ", 1)[0]:
                out = "BADMSG " + msg
            elif re.search(r"cannot read \\(\\w+:", msg):
                out = "LECATCH " + msg   # converted by load_scene's catch-all
            else:
                out = "LE"
        except BaseException as e:
            tb = traceback.format_exc().replace("\\n", " | ")[-600:]
            out = f"BAD {type(e).__name__}: {tb}"
        print("END", idx, out, flush=True)
""")

# -- mutations ------------------------------------------------------------------------------

ODD_VALUES = [None, True, False, -1, 0, 1, 2, 7, 255, 65535, 2**31, 2**32 + 1, 2**53, -2**63,
              1e308, -1e308, 1e-320, 3.5, -0.0, "", "x", "../../etc/passwd",
              "http://127.0.0.1:9/x", "data:,", "data:application/octet-stream;base64,AAAA",
              [], {}, [0], [-1], [1e308] * 3, {"a": 1}, [[]], "KHR_draco_mesh_compression"]


def _paths(tree, prefix=()):
    yield prefix
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree[:40]):
            yield from _paths(v, prefix + (i,))


def _get(tree, path):
    for p in path:
        tree = tree[p]
    return tree


def mutate_json(tree, rng: random.Random):
    tree = json.loads(json.dumps(tree))
    for _ in range(rng.randint(1, 4)):
        paths = [p for p in _paths(tree) if p]
        if not paths:
            break
        path = rng.choice(paths)
        parent, key = _get(tree, path[:-1]), path[-1]
        value = parent[key]
        op = rng.random()
        if op < 0.25 and isinstance(parent, dict):
            del parent[key]
        elif op < 0.35 and isinstance(parent, list):
            del parent[key]
        elif op < 0.6 and isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[key] = rng.choice([value + rng.randint(-3, 3), -value - 1, value * 1000,
                                      int(value) + 2**31, value / 2])
        elif op < 0.7 and isinstance(value, list) and value:
            parent[key] = value * rng.randint(2, 3) if rng.random() < 0.5 else value[:-1]
        else:
            parent[key] = rng.choice(ODD_VALUES)
    return tree


def mutate_bytes(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    op = rng.random()
    if op < 0.3 or not b:
        return bytes(b[: rng.randint(0, max(0, len(b) - 1))])
    if op < 0.7:
        for _ in range(rng.randint(1, 24)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        return bytes(b)
    if op < 0.85 and len(b) >= 4:
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(b) - 3)
            b[i:i + 4] = rng.choice([b"\xff\xff\xff\xff", b"\0\0\0\0", b"\0\0\0\x80",
                                     rng.randbytes(4)])
        return bytes(b)
    i = rng.randrange(len(b))
    if rng.random() < 0.5:
        return bytes(b[:i] + rng.randbytes(rng.randint(1, 64)) + b[i:])
    return bytes(b[:i] + b[i + rng.randint(1, 64):])


TOKENS = ["-1", "-999", "0", "99999999", "nan", "inf", "1e400", "f", "v", "vt", "vn", "/",
          "//", "usemtl", "mtllib ../x.mtl", "mtllib /etc/passwd", "#", "\\", "\x00", "o",
          "1/1/1/1", "map_Kd http://127.0.0.1:9/x.png", "newmtl", "Kd", "d -3"]


def mutate_text(data: bytes, rng: random.Random) -> bytes:
    if rng.random() < 0.3:
        return mutate_bytes(data, rng)
    lines = data.decode("utf-8", "replace").split("\n")
    for _ in range(rng.randint(1, 6)):
        op = rng.random()
        i = rng.randrange(len(lines))
        if op < 0.5:
            toks = lines[i].split(" ")
            toks[rng.randrange(len(toks))] = rng.choice(TOKENS)
            lines[i] = " ".join(toks)
        elif op < 0.7:
            del lines[i]
            if not lines:
                lines = [""]
        elif op < 0.85:
            lines.insert(i, lines[rng.randrange(len(lines))])
        else:
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
    return "\n".join(lines).encode("utf-8", "replace")


# -- cases ----------------------------------------------------------------------------------

def _copy_folder(src: Path, dst: Path):
    shutil.copytree(src, dst)
    for p in dst.rglob("*"):
        p.chmod(0o755 if p.is_dir() else 0o644)


def build_cases(out: Path) -> list:
    rng = random.Random(SEED)
    cases = []

    def new_dir(tag):
        d = out / f"{len(cases):04d}_{tag}"
        return d

    def n(k):
        return max(1, int(round(k * SCALE)))

    # glTF JSON mutations (external .bin / .png beside the file)
    for rel, count in [("BoxTextured-glTF", 60), ("SimpleSparseAccessor", 30),
                       ("one_face_mirror", 25),
                       # skins, morph targets, weights channels (docs/animation.md)
                       ("animated/blender_skinned_cylinder", 25),
                       ("animated/blender_morphed_cube", 20), ("animated/SimpleMorph", 15)]:
        src = MODELS / rel
        gltf = next(src.glob("*.gltf"))
        tree = json.loads(gltf.read_text())
        for _ in range(n(count)):
            d = new_dir("json")
            _copy_folder(src, d)
            (d / gltf.name).write_text(json.dumps(mutate_json(tree, rng)))
            cases.append(d / gltf.name)
    # GLB JSON-chunk mutations (the binary chunk intact) and GLB byte mutations
    default_glb = ROOT / "assets" / "default_scene.glb"
    for path, jcount, bcount in [(MODELS / "Box_Draco.glb", 40, 40),
                                 (MODELS / "CesiumMilkTruck.glb", 25, 25),
                                 (default_glb, 15, 20),
                                 (MODELS / "BoxWithInfinites.glb", 5, 10),
                                 (MODELS / "animated" / "RiggedSimple" / "RiggedSimple.glb",
                                  25, 15),
                                 (MODELS / "animated" / "greenman" / "greenman.glb", 15, 10)]:
        tree, binary = read_glb(path)
        data = path.read_bytes()
        for _ in range(n(jcount)):
            d = new_dir("glbjson")
            d.mkdir()
            cases.append(write_glb(d / "m.glb", mutate_json(tree, rng), binary))
        for _ in range(n(bcount)):
            d = new_dir("glbbytes")
            d.mkdir()
            (d / "m.glb").write_bytes(mutate_bytes(data, rng))
            cases.append(d / "m.glb")
    # texture bytes mutated (image decoding path)
    src = MODELS / "BoxTextured-glTF"
    png = (src / "CesiumLogoFlat.png").read_bytes()
    for _ in range(n(25)):
        d = new_dir("png")
        _copy_folder(src, d)
        (d / "CesiumLogoFlat.png").write_bytes(mutate_bytes(png, rng))
        cases.append(d / "BoxTextured.gltf")
    # OBJ and MTL
    for rel, count in [("fuze", 25), ("tinyobjloader", 60), ("polygonfaces.obj", 15),
                       ("box_UTF16BE.obj", 15), ("spot.obj", 8)]:
        src = MODELS / rel
        for _ in range(n(count)):
            d = new_dir("obj")
            if src.is_dir():
                _copy_folder(src, d)
                objs = sorted(d.glob("*.obj"))
                target = rng.choice(objs)
                mtls = sorted(d.glob("*.mtl"))
                victim = rng.choice(mtls) if mtls and rng.random() < 0.25 else target
            else:
                d.mkdir()
                target = victim = d / src.name
                shutil.copyfile(src, target)
            victim.write_bytes(mutate_text(victim.read_bytes(), rng))
            cases.append(target)
    # PLY / STL
    for rel, count in [("bunny.ply", 25), ("featuretype.STL", 25), ("Spider_ascii.stl", 15)]:
        data = (MODELS / rel).read_bytes()
        for _ in range(n(count)):
            d = new_dir("mesh")
            d.mkdir()
            p = d / rel
            mutator = mutate_text if rng.random() < 0.5 else mutate_bytes
            p.write_bytes(mutator(data, rng))
            cases.append(p)
    return cases


# -- runner ---------------------------------------------------------------------------------

class Worker:
    def __init__(self):
        self.proc = subprocess.Popen(
            [sys.executable, "-c", WORKER, str(ROOT)], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self.fd = self.proc.stdout.fileno()
        self.buf = b""
        self.sel = selectors.DefaultSelector()
        self.sel.register(self.fd, selectors.EVENT_READ)
        line = self.readline(60.0)
        assert line == "READY", f"fuzz worker did not start: {line!r}"

    def readline(self, timeout):
        """The next line from the worker; None on timeout, "" when the worker has exited."""
        deadline = time.monotonic() + timeout
        while b"\n" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not self.sel.select(left):
                return None
            chunk = os.read(self.fd, 65536)
            if not chunk:
                return ""
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line.decode("utf-8", "replace")

    def run(self, idx, path, timeout):
        self.proc.stdin.write(f"{idx}\t{path}\n".encode())
        self.proc.stdin.flush()
        deadline = time.monotonic() + timeout
        while True:
            line = self.readline(max(0.0, deadline - time.monotonic()))
            if line is None:
                return "HANG"
            if line == "":
                return f"CRASH (worker exit code {self.proc.wait()})"
            if line.startswith(f"END {idx} "):
                return line[len(f"END {idx} "):]

    def close(self):
        try:
            self.proc.stdin.close()
            self.proc.wait(timeout=10)
        except Exception:
            self.proc.kill()
            self.proc.wait()


@pytest.mark.skipif(not MODELS.is_dir(), reason="test corpus not present")
def test_fuzz_only_load_errors(tmp_path):
    cases = build_cases(tmp_path)
    assert len(cases) >= 500 * min(SCALE, 1)
    outcomes, failures = {}, []
    worker = Worker()
    t0 = time.monotonic()
    try:
        for idx, path in enumerate(cases):
            res = worker.run(idx, path, PER_CASE_S)
            kind = res.split(" ", 1)[0]
            outcomes[kind] = outcomes.get(kind, 0) + 1
            # glTF is read by pixelview's own code: every refusal must have its own message;
            # a catch-all conversion there means a check is missing. OBJ/PLY/STL parse errors
            # come from trimesh and are expected to go through the catch-all.
            if kind == "LECATCH" and path.suffix.lower() not in (".gltf", ".glb"):
                continue
            if kind not in ("OK", "LE"):
                failures.append(f"{path.relative_to(tmp_path)}: {res[:700]}")
                if kind in ("HANG", "CRASH"):
                    worker.proc.kill()
                    worker.close()
                    worker = Worker()
    finally:
        worker.close()
    elapsed = time.monotonic() - t0
    print(f"fuzz: {len(cases)} cases in {elapsed:.1f} s: {outcomes}")
    assert not failures, "\n".join(failures[:20])
    # both outcomes are exercised: mutated files that still load, and refused ones
    assert outcomes.get("OK", 0) > 20 and outcomes.get("LE", 0) > 100
