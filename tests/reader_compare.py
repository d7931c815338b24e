"""Compare what ``load_scene`` makes of a file with what the frozen old readers make of it
(``tests/legacy_readers.py``), both run live in this process: integer arrays, names, flags,
warnings and error messages exactly; float arrays to 1e-12 relative (the same parse of the
same text gives the same doubles; the margin only absorbs a reduction that a different SIMD
kernel could order differently)."""

from __future__ import annotations

import numpy as np

from legacy_readers import load_legacy

#: relative tolerance of float arrays (positions, normals, UVs, colours, transforms)
FLOAT_RTOL = 1e-12


def describe(result) -> str:
    if isinstance(result, Exception):
        return f"error: {result}"
    return f"{len(result.items)} items, warnings {result.warnings}"


def _arrays_differ(key, a, b) -> str | None:
    if (a is None) != (b is None):
        return f"{key}: {'None' if a is None else 'array'} vs {'None' if b is None else 'array'}"
    if a is None:
        return None
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return f"{key}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}"
    if a.dtype.kind in "iub":
        return None if np.array_equal(a, b) else f"{key}: integers differ"
    fa, fb = a.astype(np.float64), b.astype(np.float64)
    if not np.array_equal(np.isnan(fa), np.isnan(fb)):
        return f"{key}: NaN at different places"
    fa, fb = np.nan_to_num(fa, nan=0.0), np.nan_to_num(fb, nan=0.0)
    tol = FLOAT_RTOL * np.maximum(1.0, np.abs(fb))
    return None if (np.abs(fa - fb) <= tol).all() else f"{key}: floats differ"


def difference(new, old) -> str | None:
    """None when ``new`` and ``old`` (each a Scene or a LoadError) agree, else what differs."""
    if isinstance(new, Exception) or isinstance(old, Exception):
        if str(new) == str(old) and type(new) is type(old):
            return None
        return f"{describe(new)} != {describe(old)}"
    if list(new.warnings) != list(old.warnings):
        return f"warnings {new.warnings} != {old.warnings}"
    if len(new.items) != len(old.items):
        return f"{len(new.items)} items != {len(old.items)}"
    for i, (a, b) in enumerate(zip(new.items, old.items)):
        if a.name != b.name:
            return f"item {i}: name {a.name!r} != {b.name!r}"
        if (a.material.name, a.material.double_sided) != (b.material.name,
                                                         b.material.double_sided):
            return f"item {i}: material {a.material.name!r} != {b.material.name!r}"
        if not np.allclose(a.material.base_color, b.material.base_color, rtol=FLOAT_RTOL,
                           atol=0):
            return f"item {i}: base colour {a.material.base_color} != {b.material.base_color}"
        if (a.material.texture is None) != (b.material.texture is None):
            return f"item {i}: texture present in one only"
        for key in ("positions", "normals", "indices", "uvs", "colors", "transform"):
            why = _arrays_differ(key, getattr(a, key), getattr(b, key))
            if why:
                return f"item {i}: {why}"
    return None


def compare_file(path, limits=None) -> str | None:
    from pixelview.errors import LoadError
    from pixelview.scene.load import load_scene

    try:
        new = load_scene(path, limits)
    except LoadError as e:
        new = e
    return difference(new, load_legacy(path, limits))
