"""ASCII STL in blocks (issue 23: every reader in bounded memory).

trimesh's ``load_stl_ascii`` decodes the whole file, lowers it, cuts the text of each solid out,
splits it on ``vertex`` into a list of strings (one per corner), joins their first lines and
parses them with ``np.fromstring``: 10-20x the file. :func:`read_soup` does the same steps on
1 MiB of lines at a time (the split, the first line of each piece, the same parse), so the
numbers are the ones trimesh reads, in the same order; the corners are then welded on their
bits (:func:`.trimesh_formats.weld_soup`, as for a binary STL) before the cleanup.

ASCII text of ``solid`` ... ``endsolid`` blocks is read here, solid by solid on trimesh's own
finds: one solid with corners gives its corners; several (or none with corners) give an empty
array, as trimesh's loader gives no mesh for them (its ``{"geometry": ...}`` dict is not
loaded: "nothing to render"). Anything else (other encodings, no ``solid`` ... ``endsolid``,
``endsolid`` first, a count of numbers that is not three per corner, a token ``np.fromstring``
cannot read) returns None and takes trimesh's path unchanged, errors included.
"""

from __future__ import annotations

import warnings

import numpy as np

#: bytes of text parsed at a time (cut at a line end)
BLOCK = 1 << 20


class _NotPlain(Exception):
    pass


def read_soup(data: bytes):
    """The 3m x 3 float64 corners of the file's one solid with corners, as trimesh reads
    them; an empty (0, 3) array where trimesh's loader gives no mesh (several solids with
    corners, or none); or None (trimesh's path)."""
    if not data.isascii() or b"\0" in data:
        return None
    kept, count, seen, pos = None, 0, False, 0
    try:
        while True:                    # trimesh's loop over the solids, on the same finds
            start = _find(data, b"solid", pos)
            end = _find(data, b"endsolid", pos)
            pos = end + len(b"endsolid")
            if start < 0 or end < 0:
                break
            if start > end:
                raise _NotPlain        # trimesh: "`endsolid` precedes `solid`!"
            seen = True
            soup = _solid(data, start, end)
            if len(soup) < 3:
                continue               # trimesh skips a solid without corners
            if len(soup) % 9:
                raise _NotPlain        # trimesh's error: not three corners of three numbers
            count += 1
            kept = soup.reshape(-1, 3) if count == 1 else None
    except _NotPlain:
        return None
    if not seen:
        return None                    # no solid at all: trimesh's path (and its message)
    return kept if count == 1 else np.zeros((0, 3))


def _solid(data: bytes, start: int, end: int) -> np.ndarray:
    """The numbers after each ``vertex`` of ``data[start:end]``, as trimesh parses them."""
    parts = []
    for block in _blocks(data, start, end):
        pieces = block.lower().split(b"vertex")[1:]
        text = b" ".join(p[:p.find(b"\n")] for p in pieces)
        del pieces
        parts.append(_parse(text))
    return np.concatenate(parts) if parts else np.zeros(0)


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
