"""Digests of what ``load_scene`` makes of a file: the loader-equality oracle of issue 14.

The memory-lean loader (scene/mesh.py's chunked finalize, the binary PLY / STL readers, the OBJ
fast path) must give bit-identical arrays to the loader it replaced. ``tests/data/
loader_digests.json`` was written by this module from the code before that change
(``python tests/loader_digest.py``: it refuses to overwrite the file; delete it to regenerate
only when a change of output is intended and reviewed).
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

MODELS = Path("/work/shared/testdata/models")
FROZEN = Path(__file__).parent / "data" / "loader_digests.json"


def _h(a) -> str | None:
    if a is None:
        return None
    a = np.ascontiguousarray(a)
    return f"{a.dtype.str}{list(a.shape)}:" + hashlib.sha256(a.tobytes()).hexdigest()[:24]


def digest(scene) -> dict:
    return {
        "warnings": list(scene.warnings),
        "items": [{
            "name": it.name, "positions": _h(it.positions), "normals": _h(it.normals),
            "indices": _h(it.indices), "uvs": _h(it.uvs), "colors": _h(it.colors),
            # a skinned / morphed item's transform is the rest pose's (scene/animation.py,
            # not the loader): not part of the loader's equality
            "transform": None if it.deforms else _h(np.asarray(it.transform, np.float64)),
            "material": [it.material.name, bool(it.material.double_sided)],
        } for it in scene.items],
    }


def model_files(root: Path = MODELS) -> list:
    exts = {".ply", ".stl", ".obj", ".glb", ".gltf"}
    return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.suffix.lower() in exts)


def load_digest(path) -> dict:
    from pixelview.errors import LoadError
    from pixelview.scene.load import load_scene

    try:
        return digest(load_scene(path))
    except LoadError as e:
        return {"error": str(e)}


def add_missing() -> None:
    """``--add-missing``: digests of generated cases not yet in the file, the others left as
    they are. Run it with the OLD loader first on the path (a worktree of the commit before
    the change: ``PYTHONPATH=OLD:tests python tests/loader_digest.py --add-missing``)."""
    import tempfile

    from loader_cases import write_cases, write_mutations
    from pixelview.scene import mesh

    if hasattr(mesh, "blocks"):
        sys.exit("the memory-lean loader is on the path: digests must come from the old one")
    out = json.loads(FROZEN.read_text())
    with tempfile.TemporaryDirectory() as tmp:
        for name in write_cases(Path(tmp)):
            out.setdefault("cases/" + name, load_digest(Path(tmp) / name))
    with tempfile.TemporaryDirectory() as tmp:
        for name in write_mutations(Path(tmp)):
            out.setdefault("mutated/" + name, load_digest(Path(tmp) / name))
    FROZEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{len(out)} entries in {FROZEN}")


def main() -> None:
    if sys.argv[1:] == ["--add-missing"]:
        return add_missing()
    if FROZEN.exists():
        sys.exit(f"{FROZEN} exists: the digests are frozen (see the module docstring)")
    import tempfile

    from loader_cases import write_cases

    out = {name: load_digest(MODELS / name) for name in model_files()}
    with tempfile.TemporaryDirectory() as tmp:
        for name in write_cases(Path(tmp)):
            out["cases/" + name] = load_digest(Path(tmp) / name)
    FROZEN.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"{len(out)} files -> {FROZEN}")


if __name__ == "__main__":
    main()
