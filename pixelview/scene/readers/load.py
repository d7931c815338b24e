"""``load_scene(path)``: a model file -> :class:`~pixelview.scene.model.Scene`.

Formats: ``.glb``/``.gltf`` (the :mod:`.gltf` package, own reader), ``.obj`` (+ ``.mtl``, :mod:`.obj`, via
trimesh; plain v/f files by :mod:`.obj_plain`), ``.ply`` and ``.stl`` (:mod:`.trimesh_formats`:
binary files by :mod:`.ply_binary` / a structured view, the rest via trimesh). Every reader hands
its triangles to :func:`pixelview.scene.mesh.finalize` (cleanup, normals, re-centring). The
reader is given the only reference to the file's bytes, so it can free them once parsed (issue
14: a 100 MB model loads within 3x its size).

The only exception that leaves :func:`load_scene` is :class:`~pixelview.errors.LoadError`, with a
one-line message naming the file and the cause: every other exception a reader (or trimesh, or
Pillow, or DracoPy) raises is converted, its type named. What was dropped or repaired is listed in
``Scene.warnings``, one line each. A file with nothing left to draw is a LoadError.

See ``docs/robustness.md`` for every case and the test that covers it.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import stat
import warnings
from pathlib import Path

import numpy as np

from ...errors import LoadError
from ..animation import pose
from ..mesh import MAX_COORDINATE, world_boxes
from ..model import ReadResult, Scene
from ..objects import read_side_file
from .context import LoadContext
from .limits import LoadLimits, default as default_limits

#: The size limits (file, vertices, triangles, textures) live in :mod:`.limits`; referenced
#: buffers are bounded by their byteLength.
_HEAD = 1 << 16   # bytes looked at before parsing (binary sniff, PLY header)


#: extension -> (module, reader). Imported when first used; called directly (no wrapper frame
#: that would hold the file's bytes while the reader runs)
READERS = {".glb": (".gltf", "read_gltf"), ".gltf": (".gltf", "read_gltf"),
           ".obj": (".obj", "read_obj"), ".ply": (".trimesh_formats", "read_ply"),
           ".stl": (".trimesh_formats", "read_stl")}


def _reader(ext: str):
    module, name = READERS[ext]
    return getattr(importlib.import_module(module, __package__), name)


def _sniff(ctx, ext: str, head: bytes) -> None:
    """The first 64 KiB, before the file is read: a file that is plainly not its format (a
    300 MB file of zeros named .obj) is refused at once, not after parsing all of it. OBJ and
    glTF JSON are text, so four NUL bytes in a row (which no UTF-8 or UTF-16 text of theirs
    holds) mean binary data; a PLY starts with ``ply``, a GLB with ``glTF``, a binary STL
    says how many triangles it has."""
    if ext in (".obj", ".gltf") and b"\0\0\0\0" in head and head[:4] != b"glTF":
        kind = "an OBJ" if ext == ".obj" else "a glTF JSON"
        ctx.fail(f"not {kind} text file (binary data: {head.count(0):,} NUL bytes in its "
                 f"first {len(head):,})")
    if ext == ".ply" and not head.lstrip(b"\xef\xbb\xbf")[:3].lower() == b"ply":
        ctx.fail(f"not a PLY file (it starts with {head[:8]!r}, not 'ply')")
    if ext == ".glb" and head[:4] != b"glTF":
        ctx.fail(f"not a GLB file (magic {head[:4]!r}, expected b'glTF')")
    if (ext == ".stl" and len(head) >= 84 and head[:5].lower() != b"solid"
            and int.from_bytes(head[80:84], "little") == 0):
        ctx.fail("binary STL whose header says 0 triangles: nothing to render")


def _precheck(ctx, ext: str, data: bytes) -> None:
    """Refuse before parsing what is plainly over a limit: OBJ / PLY / STL element counts (from the text or the header) over the
    vertex or triangle limit. Each check reads the bytes once at C speed (300 MB: < 0.3 s)."""
    lim = ctx.limits
    if ext == ".obj":
        if b"\0" not in data[:_HEAD]:    # 8-bit text (UTF-16 is counted after decoding)
            lim.check_count(ctx, "vertices", data.count(b"\nv ") + data.startswith(b"v "))
            lim.check_count(ctx, "triangles", data.count(b"\nf ") + data.startswith(b"f "))
    elif ext == ".ply":
        head = data[:_HEAD]
        end = head.find(b"end_header")
        for line in head[:end if end >= 0 else len(head)].split(b"\n"):
            words = line.split()
            if len(words) == 3 and words[0] == b"element" and words[2].isdigit():
                what = {b"vertex": "vertices", b"face": "triangles"}.get(words[1])
                if what:
                    lim.check_count(ctx, what, int(words[2]))
    elif ext == ".stl":
        if len(data) >= 84 and data[:5].lower() != b"solid":
            lim.check_count(ctx, "triangles", int.from_bytes(data[80:84], "little"))
        else:
            lim.check_count(ctx, "triangles", data.count(b"endfacet"))


def _check_decoded(ctx, items: list) -> None:
    """The decoded counts of a glTF file (its accessors are only known decoded; OBJ, PLY and
    STL were counted in :func:`_precheck`); arrays shared by instances are counted once."""
    seen, verts, tris = set(), 0, 0
    for item in items:
        if id(item.indices) not in seen:
            seen.add(id(item.indices))
            verts += item.positions.shape[0]
            tris += item.indices.shape[0]
    ctx.limits.check_count(ctx, "vertices", verts)
    ctx.limits.check_count(ctx, "triangles", tris)


def _in_range(ctx, items: list) -> list:
    """Items whose world bounds lie within :data:`~.mesh.MAX_COORDINATE` (a node transform can
    carry vertices that were in range far beyond it); the others are skipped, named. One pass
    over the arrays (instances share theirs) and one batched transform of the box corners."""
    if not items:
        return items
    with np.errstate(all="ignore"):
        world = world_boxes(items)
        big = np.max(np.where(np.isfinite(world), np.abs(world), np.inf), axis=(1, 2))
    kept = []
    for it, b in zip(items, big):
        if b <= MAX_COORDINATE:
            kept.append(it)
        else:
            ctx.warn(f"mesh '{it.name}': world coordinates reach {b:.3g}, beyond the range "
                     f"|x| <= {MAX_COORDINATE:.0e}; skipped")
    return kept

def supported_extensions() -> tuple[str, ...]:
    return tuple(READERS)


def load_scene(path: str | os.PathLike, limits: LoadLimits | None = None) -> Scene:
    """Load a ``.glb .gltf .obj .ply .stl`` file. Raises LoadError only. ``limits``: the size
    limits (default: :func:`.limits.default`; the commands pass those of their flags)."""
    limits = limits or default_limits()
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
    if st.st_size > limits.file_bytes:
        raise LoadError(path, f"file of {st.st_size / 2**20:,.0f} MiB, over the limit of "
                              f"{limits.file_mb:,} MiB ({limits.flag('file_mb')} raises it)")
    ctx = LoadContext(path, limits)
    ctx.step("reading", f"{st.st_size / 2**20:,.1f} MiB")
    try:
        with open(path, "rb", buffering=0) as f:   # unbuffered: read() makes one copy
            _sniff(ctx, ext, f.read(_HEAD))    # binary named .obj: refused before reading it
            f.seek(0)
            data = f.read()
    except OSError as e:
        raise LoadError(path, f"cannot read ({e.strerror or type(e).__name__})") from None
    _precheck(ctx, ext, data)
    ctx.step("parsing")
    # the reader holds the only reference to the file's bytes, so it can let them go once it
    # has what it needs (a 100 MB PLY's bytes are freed before its normals are computed)
    owned = [data]
    del data
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = _reader(ext)(ctx, owned.pop())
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
    if ext in (".glb", ".gltf"):
        _check_decoded(ctx, items)
    if not items:
        why = f" ({ctx.warnings[0]})" if ctx.warnings else ""
        raise LoadError(path, f"nothing to render: no triangles{why}")
    items = [dataclasses.replace(item, object_id=i) for i, item in enumerate(items, start=1)]
    errors: list[str] = []
    read_side_file(path, items, ctx.warn, errors.append)   # MODEL.pixelview.json
    scene = Scene(items=items, source=str(path), warnings=ctx.final_warnings(),
                  nodes=result.nodes, node_order=result.node_order,
                  animations=result.animations, skins=result.skins,
                  files=[Path(os.path.realpath(path))] + ctx.resolver.referenced,
                  errors=errors)
    if any(it.deforms for it in items):
        scene = pose(scene, None, 0.0)        # the rest pose: joint matrices, posed bounds
    return scene
