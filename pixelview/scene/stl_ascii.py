"""ASCII STL in blocks (issue 23: every reader in bounded memory).

trimesh's ``load_stl_ascii`` decodes the whole file, lowers it, cuts the text of each solid out,
splits it on ``vertex`` into a list of strings (one per corner), joins their first lines and
parses them with ``np.fromstring``: 10-20x the file. :func:`read_soup` does the same steps on
1 MiB of lines at a time (the split, the first line of each piece, the same parse), so the
numbers are the ones trimesh reads, in the same order; the corners are then welded on their
bits (:func:`.trimesh_formats.weld_soup`, as for a binary STL) before the cleanup.

Only the common file is read here: ASCII text holding one ``solid`` ... ``endsolid``. Anything
else (other encodings, no ``endsolid``, several solids, a count of numbers that is not three
per corner, a token ``np.fromstring`` cannot read) returns None and takes trimesh's path
unchanged, errors included.
"""

from __future__ import annotations

import warnings

import numpy as np

#: bytes of text parsed at a time (cut at a line end)
BLOCK = 1 << 20


class _NotPlain(Exception):
    pass


def read_soup(data: bytes):
    """The 3m x 3 float64 corners of the file's one solid, as trimesh reads them, or None."""
    if not data.isascii() or b"\0" in data:
        return None
    start = _find(data, b"solid", 0)
    end = _find(data, b"endsolid", 0)
    if start < 0 or end < 0 or _find(data, b"solid", end + len(b"endsolid")) >= 0:
        return None                    # no solid, or several: trimesh's path
    parts = []
    try:
        for block in _blocks(data, start, end):
            pieces = block.lower().split(b"vertex")[1:]
            text = b" ".join(p[:p.find(b"\n")] for p in pieces)
            del pieces
            parts.append(_parse(text))
    except _NotPlain:
        return None
    soup = np.concatenate(parts) if parts else np.zeros(0)
    del parts
    if len(soup) < 3 or len(soup) % 9:
        return None                    # nothing, or not three corners of three numbers
    return soup.reshape(-1, 3)


def _blocks(data: bytes, start: int, stop: int):
    """``data[start:stop]`` in pieces of about :data:`BLOCK` bytes, each ending at a line end
    (the last at ``stop``)."""
    pos = start
    while pos < stop:
        end = data.find(b"\n", pos + BLOCK, stop)
        end = stop if end < 0 else end + 1
        yield data[pos:end]
        pos = end


def _find(data: bytes, word: bytes, start: int) -> int:
    """The first case-insensitive occurrence of ``word`` (no line break in it) from
    ``start``, or -1."""
    for block in _blocks(data, start, len(data)):
        at = block.lower().find(word)
        if at >= 0:
            return start + at
        start += len(block)
    return -1


def _parse(text: bytes) -> np.ndarray:
    """``np.fromstring(text, sep=" ")`` (trimesh's parse); a token it cannot read makes the
    file not plain (trimesh would stop there)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(text.decode("ascii"), sep=" ", dtype=np.float64)
        except (ValueError, DeprecationWarning):
            raise _NotPlain from None
