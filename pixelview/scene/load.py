"""``load_scene(path)``: a model file -> :class:`~pixelview.scene.model.Scene`.

Formats: ``.glb``/``.gltf`` (the :mod:`.gltf` package, own reader), ``.obj`` (+ ``.mtl``, :mod:`.obj`, via
trimesh), ``.ply`` and ``.stl`` (:mod:`.trimesh_formats`, via trimesh). Every reader hands its
triangles to :func:`pixelview.scene.mesh.finalize` (cleanup, normals, re-centring).

The only exception that leaves :func:`load_scene` is :class:`~pixelview.errors.LoadError`, with a
one-line message naming the file and the cause: every other exception a reader (or trimesh, or
Pillow, or DracoPy) raises is converted, its type named. What was dropped or repaired is listed in
``Scene.warnings``, one line each. A file with nothing left to draw is a LoadError.

See ``docs/robustness.md`` for every case and the test that covers it.
"""

from __future__ import annotations

import os
import stat
import warnings
from pathlib import Path

import numpy as np

from ..errors import LoadError
from .context import LoadContext
from .model import ReadResult, Scene

#: Largest model file read (bytes). Referenced buffers are bounded by their byteLength.
MAX_FILE_BYTES = 4 * 1024**3


def _gltf(ctx, data):
    from .gltf import read_gltf
    return read_gltf(ctx, data)


def _obj(ctx, data):
    from .obj import read_obj
    return read_obj(ctx, data)


def _ply(ctx, data):
    from .trimesh_formats import read_ply
    return read_ply(ctx, data)


def _stl(ctx, data):
    from .trimesh_formats import read_stl
    return read_stl(ctx, data)


READERS = {".glb": _gltf, ".gltf": _gltf, ".obj": _obj, ".ply": _ply, ".stl": _stl}


def _in_range(ctx, items: list) -> list:
    """Items whose world bounds lie within :data:`~.mesh.MAX_COORDINATE` (a node transform can
    carry vertices that were in range far beyond it); the others are skipped, named."""
    from .mesh import MAX_COORDINATE

    kept = []
    for item in items:
        with np.errstate(all="ignore"):
            b = item.world_bounds()
        big = float(np.max(np.abs(b))) if np.isfinite(b).all() else float("inf")
        if big <= MAX_COORDINATE:
            kept.append(item)
        else:
            ctx.warn(f"mesh '{item.name}': world coordinates reach {big:.3g}, beyond the range "
                     f"|x| <= {MAX_COORDINATE:.0e}; skipped")
    return kept


def supported_extensions() -> tuple[str, ...]:
    return tuple(READERS)


def load_scene(path: str | os.PathLike) -> Scene:
    """Load a ``.glb .gltf .obj .ply .stl`` file. Raises LoadError only."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in READERS:
        raise LoadError(path, f"unsupported file type '{ext or path.name}' (supported: "
                              f"{', '.join(READERS)})")
    try:
        st = path.stat()
    except FileNotFoundError:
        raise LoadError(path, "file not found") from None
    except OSError as e:
        raise LoadError(path, f"cannot open ({e.strerror or type(e).__name__})") from None
    if not stat.S_ISREG(st.st_mode):
        raise LoadError(path, "not a regular file")
    if st.st_size == 0:
        raise LoadError(path, "empty file (0 bytes)")
    if st.st_size > MAX_FILE_BYTES:
        raise LoadError(path, f"file of {st.st_size} bytes is over the {MAX_FILE_BYTES} limit")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise LoadError(path, f"cannot read ({e.strerror or type(e).__name__})") from None

    ctx = LoadContext(path)
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = READERS[ext](ctx, data)
    except LoadError as e:
        e.files = [Path(os.path.realpath(path))] + ctx.resolver.referenced  # what to watch
        raise
    except MemoryError:
        raise LoadError(path, "out of memory while reading") from None
    except RecursionError:
        raise LoadError(path, "structure nested too deeply (RecursionError)") from None
    except Exception as e:  # the catch-all: trimesh & co. raise anything on broken input
        msg = " ".join(str(e).split())[:160]
        raise LoadError(path, f"cannot read ({type(e).__name__}: {msg})" if msg
                        else f"cannot read ({type(e).__name__})") from None
    if not isinstance(result, ReadResult):
        result = ReadResult(items=result)
    items = _in_range(ctx, result.items)
    if not items:
        why = f" ({ctx.warnings[0]})" if ctx.warnings else ""
        raise LoadError(path, f"nothing to render: no triangles{why}")
    for i, item in enumerate(items, start=1):
        item.object_id = i
    scene = Scene(items=items, source=str(path), warnings=ctx.final_warnings(),
                  nodes=result.nodes, node_order=result.node_order,
                  animations=result.animations, skins=result.skins,
                  files=[Path(os.path.realpath(path))] + ctx.resolver.referenced)
    if any(it.deforms for it in items):
        from .animation import pose
        scene = pose(scene, None, 0.0)        # the rest pose: joint matrices, posed bounds
    return scene
