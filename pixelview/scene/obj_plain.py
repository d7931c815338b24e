"""The plain OBJ of a scanner or a mesh tool, parsed in blocks (issue 14: a 100 MB OBJ in
bounded memory).

A file of ``v x y z`` and ``f a b c ...`` lines (positive indices, the same number in every
face), comment lines, blank lines and ``o`` / ``g`` / ``s`` statements, in ASCII with ``\\n``
or ``\\r\\n`` line ends, is read here a few MB at a time straight into float64 / int32 arrays:
no decoded copy of the text, no clean-up passes over it, no token lists of the whole file. It
gives what :func:`.obj.read_obj`'s trimesh path gives for such a file (the same vertex values,
parsed by the same ``np.fromstring``; faces; the ``o`` name trimesh would pick; unreferenced
vertices removed as trimesh does). Anything else (materials, UVs, normals, colours, negative or
zero or out-of-range indices, polygons of mixed sizes, tabs, comments after a statement, NaN
spelled out, other encodings, any other statement) returns None and takes that path, unchanged.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

#: bytes of text parsed at a time (cut at a line end)
BLOCK = 1 << 20
_NUMBER = b"0123456789eE.+- "
_INDEX = b"0123456789 "
_LONG = re.compile(rb"\d{11}")     # an index past int32 (or an overflow of int64)


class _NotPlain(Exception):
    pass


def read_plain(data: bytes):
    """``(name, vertices n x 3 float64, faces m x k int)`` or None (see the module doc)."""
    try:
        return _read(data)
    except _NotPlain:
        return None


def _read(data: bytes):
    if (not data.isascii() or b"\0" in data or b"\\" in data or b"\t" in data
            or b"\f" in data or b"\v" in data or b"mtllib" in data or b"usemtl" in data
            or data.count(b"\r") != data.count(b"\r\n")):
        raise _NotPlain
    nv = data.count(b"\nv ") + data.startswith(b"v ")
    nf = data.count(b"\nf ") + data.startswith(b"f ")
    if not nv or not nf:
        raise _NotPlain
    v = np.empty((nv, 3), dtype=np.float64)
    f = None                           # m x k, k (indices per face) the same in every face
    iv = jf = 0
    name, starter = None, False        # the first o / g / s / f statement names the mesh
    pos = 0
    while pos < len(data):
        end = data.find(b"\n", pos + BLOCK)
        end = len(data) if end < 0 else end + 1
        block = data[pos:end].replace(b"\r\n", b"\n")
        pos = end
        if (b"  " in block or b" \n" in block or b"\n " in block or block.startswith(b" ")
                or block.endswith(b" ")):
            raise _NotPlain            # irregular blanks: the clean-up path normalises them
        lines = block.split(b"\n")
        del block
        vl = [ln[2:] for ln in lines if ln[:2] == b"v "]
        fl = [ln[2:] for ln in lines if ln[:2] == b"f "]
        for ln in lines:
            head = ln[:2]
            if head in (b"v ", b"f ") or not ln or ln[:1] == b"#":
                if not starter and head == b"f ":
                    starter = True
                continue
            if head not in (b"o ", b"g ", b"s ") or b"#" in ln:
                raise _NotPlain
            if not starter:
                starter = True
                if head == b"o ":
                    name = ln[2:].decode("ascii").strip() or None
                    if name is None:
                        raise _NotPlain
        del lines
        if iv + len(vl) > nv or jf + len(fl) > nf:
            raise _NotPlain
        if vl:
            v[iv:iv + len(vl)] = _numbers(vl)
            iv += len(vl)
        if fl:
            counts = set(map(_spaces, fl))
            if len(counts) != 1:
                raise _NotPlain        # polygons of different sizes: trimesh's slow loop
            width = counts.pop() + 1
            if f is None:
                f = np.empty((nf, width), dtype=np.int32)
            if width != f.shape[1]:
                raise _NotPlain
            f[jf:jf + len(fl)] = _indices(fl, width)
            jf += len(fl)
        del vl, fl
    if iv != nv or jf != nf or f.shape[1] < 3:
        raise _NotPlain
    if f.min() < 1 or f.max() > len(v):
        raise _NotPlain                # zero or out of range: the careful path drops them
    f -= 1
    # as trimesh does: only the vertices the faces use, in file order
    used = np.zeros(len(v), dtype=bool)
    used[f] = True
    if not used.all():
        remap = np.cumsum(used, dtype=f.dtype) - 1
        f = remap[f]
        v = v[used]
    return name or "geometry", v, f


def _spaces(line: bytes) -> int:
    return line.count(b" ")


def _numbers(lines: list) -> np.ndarray:
    if set(map(_spaces, lines)) != {2}:
        raise _NotPlain                # not three numbers on every line
    text = b" ".join(lines)
    if text.translate(None, _NUMBER) or b"+e" in text or b"-e" in text:
        raise _NotPlain                # nan / inf / other spellings: the clean-up path
    arr = _parse(text, np.float64)
    if arr.size != 3 * len(lines):
        raise _NotPlain
    return arr.reshape(-1, 3)


def _indices(lines: list, width: int) -> np.ndarray:
    text = b" ".join(lines)
    if text.translate(None, _INDEX) or _LONG.search(text):
        raise _NotPlain                # '/' (UVs, normals), '-' (relative indices), ...
    arr = _parse(text, np.int64)
    if arr.size != width * len(lines) or arr.max() >= 2**31:
        raise _NotPlain
    return arr.astype(np.int32).reshape(-1, width)


def _parse(text: bytes, dtype) -> np.ndarray:
    """``np.fromstring(text, sep=" ")`` (what trimesh parses OBJ numbers with); a token it
    cannot read makes the file not plain."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(text.decode("ascii"), sep=" ", dtype=dtype)
        except (ValueError, DeprecationWarning):
            raise _NotPlain from None
