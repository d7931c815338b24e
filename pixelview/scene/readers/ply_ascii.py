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
short / long lines, NaN / inf in an integer property, a word ``np.fromstring`` cannot
read, too few lines, text after the last element, line breaks other than ``\n`` / ``\r\n``),
which takes trimesh's path unchanged, errors included. Blank lines inside an element make
trimesh's path fail: :func:`_blank_outcome` raises its error after one pass over the lines.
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


class _Blank(Exception):
    """A blank line inside an element: trimesh's path fails (:func:`_blank_outcome`)."""


def read_ascii(data: bytes, elements: list, offset: int):
    """trimesh-``load_ply``-like keyword dict (see the module doc), or None. A file with blank
    lines inside an element raises the error trimesh's path raises for it
    (:func:`_blank_outcome`)."""
    try:
        try:
            return _read(data, elements, offset)
        except _Blank:
            pass                       # (outside the handler: _read's arrays are freed)
        _blank_outcome(data, elements, offset)
    except _NotPlain:
        pass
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
    if not data[pos:len(data) if end < 0 else end].strip():
        raise _Blank                   # a blank first line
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
        ends, per_line = _lines(block, end == len(data))
        take = min(count - done, len(ends))
        block, per_line = block[:ends[take - 1] + 1], per_line[:take]
        spelled = block.translate(None, _KEEP)
        if spelled.translate(None, _WORDS):
            raise _NotPlain            # letters of no nan / inf, comments, other characters
        if (per_line != width).any():
            if not per_line.all():
                raise _Blank           # a blank line inside the element
            raise _NotPlain            # short or long lines: trimesh's other loop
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


def _lines(block: bytes, at_end: bool):
    """(the offset of each line's ``\\n`` in ``block`` (the block's length for a last line
    without one, when ``at_end``), the number of blank-separated words on each line)."""
    a = np.frombuffer(block, dtype=np.uint8)
    ends = np.flatnonzero(a == 10)
    if at_end and len(a) and (not len(ends) or ends[-1] != len(a) - 1):
        ends = np.append(ends, len(a))          # the last line, without its '\n'
    word = a > 32
    starts = np.flatnonzero(word & ~np.concatenate(([False], word[:-1])))
    return ends, np.diff(np.searchsorted(starts, ends), prepend=0)


def _blank_outcome(data: bytes, elements: list, offset: int) -> None:
    """What trimesh's path does with blank lines inside an element, found by one pass over the
    lines in blocks (no per-line arrays). Its ``_ply_ascii`` parses every line with
    ``np.fromstring`` (an empty line gives no value, a line of only blanks the one value -1)
    and gives each element the next ``count`` lines, so a blank vertex line shifts vertex
    lines into the face element; an element whose rows differ in length is read row by row
    (``_load_element_different``): the first face row too short to hold its list count
    (an empty one) raises ``IndexError`` there; failing that, when the vertex rows differ in
    length, the vertices come back as an object array of arrays and the reader's
    ``astype(float64)`` of them raises ``ValueError``. Raises that error, or
    :class:`_NotPlain` where the outcome depends on more than that (a face count NaN / inf
    before it, a ``texcoord`` list, vertex UVs, too few lines, face rows all alike or vertex
    rows all alike, a word ``np.fromstring`` fails on anywhere: trimesh parses every line
    first)."""
    regions, line = {}, 0
    for name, count, props in elements:
        regions[name] = (line, line + count, props)
        line += count
    v0, v1, vprops = regions["vertex"]
    f0, f1, fprops = regions["face"]
    if "texcoord" in {p for p, _ in fprops} or any(
            set(pair) <= {p for p, _ in vprops} for pair in UV_PAIRS):
        raise _NotPlain
    cc = next(i for i, (p, t) in enumerate(fprops) if isinstance(t, tuple))  # the count column
    first = None                        # the width of the first face row without a count
    fwidth = None                       # the first face row's width
    fragged = False                     # whether the face rows differ in width
    xyz = [i for i, (p, _) in enumerate(vprops) if p in ("x", "y", "z")]
    held = np.zeros((2, len(xyz)), dtype=bool)   # some vertex row lacks / holds x, y, z
    line, pos = 0, offset
    while pos < len(data):             # every line: trimesh parses each before any element
        end = data.find(b"\n", pos + BLOCK)
        end = len(data) if end < 0 else end + 1
        block = data[pos:end]
        if block.translate(None, _KEEP).translate(None, _WORDS):
            raise _NotPlain            # a line np.fromstring fails on (or another break)
        ends, words = _lines(block, end == len(data))
        values = _parse(block)
        if values.size != int(words.sum()):
            raise _NotPlain
        a = np.frombuffer(block, dtype=np.uint8)
        starts = np.concatenate(([0], ends[:-1] + 1))
        cr = (ends > starts) & (a[np.maximum(ends - 1, 0)] == 13)
        blanks = (words == 0) & (ends - starts - cr > 0)    # only blanks: the value -1
        width = np.where(blanks, 1, words)
        rows = np.arange(line, line + len(ends))
        vw = width[(rows >= v0) & (rows < v1)]
        for k, col in enumerate(xyz):
            held[:, k] |= (vw <= col).any(), (vw > col).any()
        fr = np.flatnonzero((rows >= f0) & (rows < f1))
        if fr.size:
            fwidth = int(width[fr[0]]) if fwidth is None else fwidth
            fragged = fragged or bool((width[fr] != fwidth).any())
        if fr.size and first is None:
            at = np.concatenate(([0], np.cumsum(words)[:-1]))[fr] + cc
            short = width[fr] <= cc
            count = np.where(blanks[fr] | short, -1.0, values[np.where(short, 0, at)
                                                              if values.size else 0])
            bad = short | ~np.isfinite(count)
            if bad.any():
                j = int(np.argmax(bad))
                if not short[j]:
                    raise _NotPlain    # int(NaN / inf): another error, not followed here
                first = int(width[fr[j]])
        line += len(ends)
        pos = end
    if first is not None and fragged:
        np.empty(first)[cc]             # the IndexError trimesh's row loop raises
    if (first is not None or line < max(v1, f1) or v1 - v0 < 2
            or not (held[0] & held[1]).any()):
        raise _NotPlain                 # rows all alike, too few lines, vertices read whole
    # some vertex rows hold x (y, z) and some do not: trimesh's vertices are an object array
    # of one- and no-value arrays, which numpy's astype does not convert
    probe = np.empty(1, dtype=object)
    probe[0] = np.zeros(1, np.dtype(dict(vprops)["x"]))
    probe.astype(np.float64)
    raise _NotPlain                     # not reached while that astype raises
