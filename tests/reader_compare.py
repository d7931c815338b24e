"""Compare what ``load_scene`` makes of a file with what the frozen old readers make of it,
both run live in this process (``loader_digest.legacy_readers``: ``tests/legacy_formats.py``,
``tests/legacy_obj.py``, ``tests/legacy_mesh.py``, the code before the memory-lean loaders):
every array bit for bit (one process runs the same numpy kernels for both), the same warnings
and errors word for word, names, materials (base colour, texture or none) and culling flags."""

from __future__ import annotations

from loader_digest import differences, legacy_readers, load


def _materials(new, old) -> list:
    if isinstance(new, str) or isinstance(old, str) or len(new.items) != len(old.items):
        return []
    return [f"item {i} base colour / texture" for i, (a, b) in enumerate(zip(new.items, old.items))
            if tuple(a.material.base_color) != tuple(b.material.base_color)
            or (a.material.texture is None) != (b.material.texture is None)]


def compare_file(path) -> list:
    """[] when the current and the old loader agree on ``path``, else what differs."""
    new = load(path)
    with legacy_readers():
        old = load(path)
    return differences(new, old) + _materials(new, old)
