"""The loader-equality oracle of issue 14: what ``load_scene`` makes of a file, against the loader
it replaced, on any CPU.

Two parts (issue 23 item 1: bit-exact hashes of float results depend on the SIMD kernels numpy
picks for the CPU, so a digest frozen on one machine failed on another):

- **frozen** (``tests/data/loader_digests.json``): what is the same on every CPU: the error
  message, word for word, or the warnings, each item's name, material, and the dtype and shape
  of every array (vertex and triangle counts). Written from the old loader's output on the
  development machine (the digests it held before carried hashes of the arrays; those were
  dropped, the rest kept as it was);
- **live**: the same file loaded by the old loader in the same process (``legacy_readers``:
  the readers and the cleanup as they were before the memory-lean change, frozen in
  ``tests/legacy_formats.py``, ``tests/legacy_obj.py``, ``tests/legacy_mesh.py``), every array
  compared bit for bit. In one process both run the same numpy kernels, so bit-identical is
  what the memory-lean code promises and what is checked, on any CPU.

``python tests/loader_digest.py`` writes the frozen file from the old loader (it refuses to
overwrite it; delete it to regenerate only when a change of output is intended and reviewed);
``--add-missing`` adds the generated cases not yet in it.
"""

from __future__ import annotations

import contextlib
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))      # run as a script: the legacy modules
from pixelview.testing.testdata import models_dir  # noqa: E402

MODELS = models_dir()
FROZEN = Path(__file__).parent / "data" / "loader_digests.json"
ARRAYS = ("positions", "normals", "indices", "uvs", "colors")


def _shape(a) -> str | None:
    return None if a is None else f"{a.dtype.str}{list(a.shape)}"


def digest(scene) -> dict:
    """The part of a loaded scene that is the same on every CPU."""
    return {
        "warnings": list(scene.warnings),
        "items": [{"name": it.name, **{k: _shape(getattr(it, k)) for k in ARRAYS},
                   "material": [it.material.name, bool(it.material.double_sided)]}
                  for it in scene.items],
    }


def load(path):
    """The scene, or the LoadError's message (the one-line error the user sees)."""
    from pixelview.errors import LoadError
    from pixelview.scene.readers.load import load_scene

    try:
        return load_scene(path)
    except LoadError as e:
        return str(e)


def load_digest(path) -> dict:
    got = load(path)
    return {"error": got} if isinstance(got, str) else digest(got)


@contextlib.contextmanager
def legacy_readers():
    """``load_scene`` with the readers and the cleanup of before the memory-lean change."""
    import legacy_mesh
    from pixelview.scene.readers import load as load_module
    from pixelview.scene.readers.gltf import meshes

    readers, finalize = dict(load_module.READERS), meshes.finalize
    load_module.READERS.update({".obj": ("legacy_obj", "read_obj"),
                                ".ply": ("legacy_formats", "read_ply"),
                                ".stl": ("legacy_formats", "read_stl")})
    meshes.finalize = legacy_mesh.finalize
    try:
        yield
    finally:
        load_module.READERS.clear()
        load_module.READERS.update(readers)
        meshes.finalize = finalize


def differences(new, old) -> list:
    """Where two results of ``load`` (one process) differ: [] when they are the same, every
    array bit for bit (a skinned / morphed item's transform is the rest pose's, made by
    scene/animation.py, not by the loader: not compared)."""
    if isinstance(new, str) or isinstance(old, str):
        return [] if new == old else ["error"]
    out = [] if new.warnings == old.warnings else ["warnings"]
    if len(new.items) != len(old.items):
        return out + ["items"]
    for i, (a, b) in enumerate(zip(new.items, old.items)):
        for k in ARRAYS:
            x, y = getattr(a, k), getattr(b, k)
            if (x is None) != (y is None) or x is not None and (
                    _shape(x) != _shape(y) or x.tobytes() != y.tobytes()):
                out.append(f"item {i} {k}")
        if not a.deforms and not np.array_equal(a.transform, b.transform):
            out.append(f"item {i} transform")
        if (a.name, a.material.name, a.material.double_sided) != \
                (b.name, b.material.name, b.material.double_sided):
            out.append(f"item {i} name/material")
    return out


def model_files(root: Path = MODELS) -> list:
    exts = {".ply", ".stl", ".obj", ".glb", ".gltf"}
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.suffix.lower() in exts)


def _old_digests(out: dict, add_only: bool) -> dict:
    import tempfile

    from loader_cases import write_cases, write_mutations

    with legacy_readers(), tempfile.TemporaryDirectory() as tmp:
        paths = {} if add_only else {name: MODELS / name for name in model_files()}
        for prefix, write in (("cases/", write_cases), ("mutated/", write_mutations)):
            paths.update({prefix + n: Path(tmp) / prefix / n
                          for n in write(Path(tmp) / prefix)})
        for key, path in paths.items():
            if key not in out:
                out[key] = load_digest(path)
    return out


def main() -> None:
    add_only = sys.argv[1:] == ["--add-missing"]
    if FROZEN.exists() and not add_only:
        sys.exit(f"{FROZEN} exists: the digests are frozen (see the module docstring)")
    out = _old_digests(json.loads(FROZEN.read_text()) if add_only else {}, add_only)
    FROZEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{len(out)} entries in {FROZEN}")


if __name__ == "__main__":
    main()
