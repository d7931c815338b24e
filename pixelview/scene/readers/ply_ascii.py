"""ASCII PLY in blocks (issue 23: every reader in bounded memory).

trimesh's ``load_ply`` splits the whole decoded text into lines and parses each line into a
float64 array (a Python object per row: 10-20x the file); its columns then become the
properties' types (``astype``). Here a ``vertex`` element of scalar properties and a ``face``
element of one index list (``vertex_indices`` / ``vertex_index``; optionally a ``texcoord`` list
of two numbers per corner after it, every row's lengths then those of the first) beside scalar
properties are read 1 MiB of lines at a time: each block is checked (only digits, signs, dots,
exponents, blanks and the letters of nan / inf, each word then parsed or refused by
``np.fromstring``; every line holding the number of values its element's first line holds,
as trimesh's ``np.vstack`` requires), parsed by the same ``np.fromstring(sep=" ")`` and its
columns cast to the same types straight into preallocated arrays. :func:`read_ascii` returns
what :func:`.ply_binary.read_views` returns for a binary file, or None for anything else
(other elements, lists in the vertex element, another second list, one face with two lists,
blank / short / long lines, NaN / inf in an integer property, a word ``np.fromstring`` cannot
read, too few lines, text after the last element, line breaks other than ``\n`` / ``\r\n``),
which takes trimesh's path unchanged, errors included.
"""

from __future__ import annotations

import warnings

import numpy as np

from .ply_fields import COLORS as _COLORS, UV_PAIRS, uvs

#: bytes of text parsed at a time (cut at a line end)
BLOCK = 1 << 20
_KEEP = b"0123456789eE.+- \t\r\n"
#: the letters of ``nan`` / ``inf`` / ``infinity`` (any case), which ``np.fromstring`` reads
_WORDS = b"nNaAiIfFtTyY"
_INDEX_NAMES = ("vertex_index", "vertex_indices")
_WANTED = ("x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha",
           "texture_u", "texture_v", "u", "v", "s", "t")


class _NotPlain(Exception):
    pass


def read_ascii(data: bytes, elements: list, offset: int):
    """trimesh-``load_ply``-like keyword dict (see the module doc), or None."""
    try:
        return _read(data, elements, offset)
    except _NotPlain:
        return None


def _read(data: bytes, elements: list, offset: int) -> dict:
    if sorted(e[0] for e in elements) != ["face", "vertex"] or not data.isascii():
        raise _NotPlain
    if data.count(b"\r", offset) != data.count(b"\r\n", offset):
        raise _NotPlain                # a lone '\r' is a line break to str.splitlines
    cols, pos = {}, offset
    for name, count, props in elements:
        if count == 0:
            raise _NotPlain
        lists = [p for p, t in props if isinstance(t, tuple)]
        if name == "vertex" and lists:
            raise _NotPlain
        if name == "face" and (lists[1:] not in ([], ["texcoord"])
                               or lists[0] not in _INDEX_NAMES):
            raise _NotPlain
        layout, width = _layout(data, pos, props)
        if len(lists) == 2 and (count == 1 or layout["texcoord"][1] != 2 * layout[lists[0]][1]):
            raise _NotPlain            # trimesh's squeeze of one row; not two per corner
        out = {p: np.empty((count, k) if k else count, dt) for p, (c, k, dt) in layout.items()
               if p in _WANTED or k}
        # two lists: trimesh reads each row's own lengths, so each row must hold the first's
        check = [(layout[p][0] - 1, layout[p][1]) for p in lists] if len(lists) == 2 else []
        pos = _rows(data, pos, count, width, layout, out, check)
        cols[name] = out
    if data[pos:].translate(None, b" \t\r\n"):
        raise _NotPlain                # trimesh parses every line after them too
    vert, face = cols["vertex"], cols["face"]
    result = {"vertices": np.column_stack([vert[c] for c in "xyz"]),
              "faces": next(face[p] for p in _INDEX_NAMES if p in face)}
    if {"nx", "ny", "nz"} <= vert.keys():
        result["vertex_normals"] = np.column_stack([vert[c] for c in ("nx", "ny", "nz")])
    for key, el in (("vertex_colors", vert), ("face_colors", face)):
        have = [c for c in _COLORS if c in el]
        result[key] = np.column_stack([el[c] for c in have]) if len(have) >= 3 else None
    uv = next((pair for pair in UV_PAIRS if set(pair) <= vert.keys()), None)
    if uv is not None or "texcoord" in face:
        cols = None if uv is None else (vert[uv[0]], vert[uv[1]])
        result["uvs"] = uvs(len(vert["x"]), result["faces"], face.get("texcoord"), cols)
        if result["uvs"] is None:
            raise _NotPlain
    return result


def _layout(data: bytes, pos: int, props: list):
    """({property: (first column, list length or 0, dtype)}, values per line), the list
    length read from the element's first line as trimesh reads it."""
    end = data.find(b"\n", pos)
    first = _parse(data[pos:len(data) if end < 0 else end])
    layout, col = {}, 0
    for p, t in props:
        if isinstance(t, tuple):
            if col >= len(first):
                raise _NotPlain
            k = int(first[col])
            if k < 3:
                raise _NotPlain
            layout[p] = (col + 1, k, np.dtype(t[1]))
            col += 1 + k
        else:
            layout[p] = (col, 0, np.dtype(t))
            col += 1
    if col != len(first):
        raise _NotPlain                # trimesh would read fewer or more columns
    return layout, col


def _rows(data: bytes, pos: int, count: int, width: int, layout: dict, out: dict,
          check: list) -> int:
    """Parses ``count`` lines of ``width`` numbers from ``pos`` into ``out``, each holding
    ``k`` in column ``c`` for each ``(c, k)`` of ``check``; the position after them."""
    done = 0
    while done < count:
        if pos >= len(data):
            raise _NotPlain            # fewer lines than the header says
        end = data.find(b"\n", pos + BLOCK)
        end = len(data) if end < 0 else end + 1
        block = data[pos:end]
        a = np.frombuffer(block, dtype=np.uint8)
        ends = np.flatnonzero(a == 10)
        if end == len(data) and (not len(ends) or ends[-1] != len(a) - 1):
            ends = np.append(ends, len(a))          # the last line, without its '\n'
        take = min(count - done, len(ends))
        block, a = block[:ends[take - 1] + 1], a[:ends[take - 1] + 1]
        spelled = block.translate(None, _KEEP)
        if spelled.translate(None, _WORDS):
            raise _NotPlain            # letters of no nan / inf, comments, other characters
        word = a > 32
        starts = np.flatnonzero(word & ~np.concatenate(([False], word[:-1])))
        per_line = np.diff(np.searchsorted(starts, ends[:take]), prepend=0)
        if (per_line != width).any():
            raise _NotPlain            # blank, short or long lines: trimesh's other loop
        rows = _parse(block)
        if rows.size != take * width:
            raise _NotPlain
        rows = rows.reshape(take, width)
        if spelled and not all(np.isfinite(rows[:, c:c + (k or 1)]).all()
                               for p, (c, k, dt) in layout.items() if dt.kind != "f"):
            raise _NotPlain            # NaN / inf cast to an integer type: numpy warns
        if any((rows[:, c] != k).any() for c, k in check):
            raise _NotPlain            # a row whose lists differ from the first row's
        for p, arr in out.items():
            c, k, dt = layout[p]
            arr[done:done + take] = rows[:, c:c + k].astype(dt) if k else rows[:, c].astype(dt)
        done += take
        pos += len(block)
    return pos


def _parse(text: bytes) -> np.ndarray:
    """``np.fromstring(text, sep=" ")`` (trimesh's parse of each line); a token it cannot read
    makes the file not plain."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(text.decode("ascii"), sep=" ")
        except (ValueError, DeprecationWarning, UnicodeDecodeError):
            raise _NotPlain from None
