"""The plain OBJ of a scanner or a mesh tool, parsed in blocks (issue 14: a 100 MB OBJ in
bounded memory).

A file of ``v x y z``, ``vt``, ``vn`` and ``f`` lines (positive indices written alike in every
face: ``a b c``, ``a/t``, ``a//n`` or ``a/t/n``, the same number of corners), comment lines,
blank lines and ``o`` / ``g`` / ``s`` statements, in ASCII with ``\\n`` or ``\\r\\n`` line ends,
is read here 1 MiB at a time straight into preallocated float64 / int arrays: no decoded copy
of the text, no clean-up passes over it, no token lists of the whole file. It gives what
:func:`.obj.read_obj`'s trimesh path gives for such a file: the same values, parsed by the
same ``np.fromstring``; the faces split by trimesh's own ``_parse_faces_vectorized`` and
vertices unmerged by its ``unmerge_faces`` where UVs or normals differ; the ``o`` name trimesh
would pick; unreferenced vertices removed as trimesh does. A v / f file keeps int32 faces and
no other copy (the bounded-memory case); one with UVs / normals pays trimesh's unmerging.
Anything else (materials, vertex colours, negative / zero / out-of-range indices, polygons of
mixed sizes, tabs, comments after a statement, NaN spelled out, other encodings, any other
statement) returns None and takes the old path, unchanged.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

#: bytes of text parsed at a time (cut at a line end)
BLOCK = 1 << 20
_NUMBER = b"0123456789eE.+- "
_INDEX = b"0123456789 /"
_DIGITS = b"0123456789"
_LONG = re.compile(rb"\d{11}")     # an index past int32 (or an overflow of int64)


class _NotPlain(Exception):
    pass


def read_plain(owned: list):
    """``(name, geometry)`` or None (see the module doc). ``geometry`` holds what trimesh's
    ``load_obj`` gives for the file's one mesh: ``vertices`` (float64) and ``faces`` (int32 for
    a v / f file), and with ``vt`` / ``vn`` indices also ``vertex_normals`` and ``visual``.

    ``owned``: a one-element list holding the file's bytes. When the file is plain the bytes
    are taken out of it and freed once parsed (before the vertices are unmerged); when it is
    not, they are put back for the other path."""
    data = owned.pop()
    try:
        name, parsed = _read(data)
    except Exception:              # _NotPlain, or anything unforeseen: the other path decides
        owned.append(data)
        return None
    del data
    if isinstance(parsed, tuple):
        parsed = _with_attributes(*parsed)
    return name, parsed


class _Arrays:
    """A preallocated n x k array filled block by block (k from the first line)."""

    def __init__(self, count: int):
        self.count, self.filled, self.array = count, 0, None

    def add(self, rows: np.ndarray) -> None:
        if self.array is None:
            self.array = np.empty((self.count, rows.shape[1]), dtype=rows.dtype)
        if rows.shape[1] != self.array.shape[1] or self.filled + len(rows) > self.count:
            raise _NotPlain            # rows of different widths: trimesh's slow loop
        self.array[self.filled:self.filled + len(rows)] = rows
        self.filled += len(rows)

    def done(self) -> np.ndarray | None:
        if self.filled != self.count:
            raise _NotPlain
        return self.array


def _read(data: bytes):
    if (not data.isascii() or b"\0" in data or b"\\" in data or b"\t" in data
            or b"\f" in data or b"\v" in data or b"mtllib" in data or b"usemtl" in data
            or data.count(b"\r") != data.count(b"\r\n")):
        raise _NotPlain
    count = {k: data.count(b"\n" + k + b" ") + data.startswith(k + b" ")
             for k in (b"v", b"vt", b"vn", b"f")}
    if not count[b"v"] or not count[b"f"]:
        raise _NotPlain
    arrays = {k: _Arrays(n) for k, n in count.items()}
    skeleton = sample = None           # every face line alike: digits apart, the same text
    name, starter = None, False        # the first o / g / s / f statement names the mesh
    pos = 0
    while pos < len(data):
        end = data.find(b"\n", pos + BLOCK)
        end = len(data) if end < 0 else end + 1
        block = data[pos:end].replace(b"\r\n", b"\n")
        pos = end
        if (b"  " in block or b" \n" in block or b"\n " in block or block.startswith(b" ")
                or block.endswith(b" ") or b"/ " in block or b" /" in block
                or b"/\n" in block or block.endswith(b"/") or b"///" in block):
            raise _NotPlain            # irregular blanks / slashes: the clean-up path
        lines = block.split(b"\n")
        del block
        sel = {k: [ln[len(k) + 1:] for ln in lines if ln[:len(k) + 1] == k + b" "]
               if count[k] else [] for k in (b"v", b"vt", b"vn", b"f")}
        for ln in lines:
            head = ln[:2]
            if head in (b"v ", b"f ", b"vt", b"vn") or not ln or ln[:1] == b"#":
                if head in (b"vt", b"vn") and ln[2:3] != b" ":
                    raise _NotPlain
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
        for k in (b"v", b"vt", b"vn"):
            if sel[k]:
                arrays[k].add(_numbers(sel[k], (3,) if k != b"vt" else (2, 3)))
        fl = sel.pop(b"f")
        del sel
        if fl:
            if skeleton is None:
                skeleton, sample = fl[0].translate(None, _DIGITS), fl[0].decode("ascii")
            if set(map(_skeleton, fl)) != {skeleton}:
                raise _NotPlain        # polygons of different sizes or index forms
            arrays[b"f"].add(_indices(fl, len(sample.replace("/", " ").split()),
                                      np.int32 if b"/" not in skeleton else np.int64))
        del fl
    v, vt, vn, f = (arrays[k].done() for k in (b"v", b"vt", b"vn", b"f"))
    if b"/" in skeleton:
        return name or "geometry", _split_faces(v, vt, vn, f, sample)
    if f.shape[1] < 3 or f.min() < 1 or f.max() > len(v):
        raise _NotPlain                # zero or out of range: the careful path drops them
    f -= 1
    # as trimesh does: only the vertices the faces use, in file order
    used = np.zeros(len(v), dtype=bool)
    used[f] = True
    if not used.all():
        remap = np.cumsum(used, dtype=f.dtype) - 1
        f = remap[f]
        v = v[used]
    return name or "geometry", {"vertices": v, "faces": f}


def _split_faces(v, vt, vn, array, sample: str) -> tuple:
    """The face rows split into vertex / UV / normal indices by trimesh's own function, every
    index checked (before the file's bytes are let go: a file that fails here still takes the
    other path)."""
    from trimesh.exchange.obj import _parse_faces_vectorized

    if array.min() < 1:
        raise _NotPlain
    array -= 1
    faces, faces_tex, faces_norm = _parse_faces_vectorized(array=array,
                                                           columns=array.shape[1],
                                                           sample_line=sample)
    if faces.shape[1] < 3 or faces.max() >= len(v):
        raise _NotPlain                # out of range: the careful path drops them
    for idx, vals in ((faces_tex, vt), (faces_norm, vn)):
        if idx is not None and (vals is None or idx.max() >= len(vals)):
            raise _NotPlain
    return v, vt, vn, faces, faces_tex, faces_norm


def _with_attributes(v, vt, vn, faces, faces_tex, faces_norm) -> dict:
    """trimesh's ``load_obj`` from its parsed arrays on (one mesh, no material): vertices
    unmerged where their UVs or normals differ (:func:`unmerge_faces`)."""
    from trimesh.visual.texture import TextureVisuals

    vt = None if vt is None else vt[:, :2]
    if faces_tex is not None:
        if faces_norm is not None and len(faces_norm) == len(faces):
            new_faces, mask_v, mask_vt, mask_vn = unmerge_faces(faces, faces_tex, faces_norm)
        else:
            mask_vn = None
            new_faces, mask_v, mask_vt = unmerge_faces(faces, faces_tex)
        uv = vt[mask_vt]
    else:
        uv = None
        if vn is not None and np.shape(faces_norm) == faces.shape:
            new_faces, mask_v, mask_vn = unmerge_faces(faces, faces_norm)
        else:
            mask_v = np.zeros(len(v), dtype=bool)
            mask_v[faces] = True
            inverse = np.zeros(len(v), dtype=np.int64)
            inverse[mask_v] = np.arange(mask_v.sum())
            new_faces = inverse[faces]
            mask_vn = None
    g = {"vertices": v[mask_v].copy(), "faces": new_faces}
    if mask_vn is not None:
        normals = vn[mask_vn]
        if normals.shape == g["vertices"].shape:
            g["vertex_normals"] = normals
    g["visual"] = TextureVisuals(uv=uv) if uv is not None and len(uv) == len(g["vertices"]) \
        else None
    return g


def unmerge_faces(faces, *args):
    """``trimesh.visual.texture.unmerge_faces(faces, *args)`` (``maintain_faces=False``), the
    same steps and results, but its ``np.unique`` (about 7x its input's memory in numpy 2.4)
    done as the stable sort it is: the (vertex, UV, normal) index rows hashed by trimesh's
    ``hashable_rows``, unique rows at their first occurrence in hash order, the vertex order
    by the same ``argsort``."""
    from trimesh.grouping import hashable_rows

    stack = np.column_stack([np.asanyarray(faces).reshape(-1)]
                            + [np.asanyarray(a).reshape(-1) for a in args])
    rows = hashable_rows(stack)
    perm = np.argsort(rows, kind="mergesort")      # what np.unique uses for return_index
    srt = rows[perm]
    del rows
    new = np.empty(srt.shape, dtype=bool)
    new[:1] = True
    if srt.dtype.kind == "V":
        new[1:] = srt[1:] != srt[:-1]
    else:
        np.not_equal(srt[1:], srt[:-1], out=new[1:])
    del srt
    unique = perm[new]
    inverse = np.empty(perm.shape, dtype=np.intp)
    inverse[perm] = np.cumsum(new) - 1
    del perm, new
    pairs = stack[unique]
    del stack, unique
    order = pairs[:, 0].argsort()
    pairs = pairs[order]
    remap = np.zeros(len(order), dtype=np.int64)
    remap[order] = np.arange(len(order))
    new_faces = remap[inverse].reshape((-1, faces.shape[1]))
    return [new_faces, *pairs.T]


def _skeleton(line: bytes) -> bytes:
    return line.translate(None, _DIGITS)


def _spaces(line: bytes) -> int:
    return line.count(b" ")


def _numbers(lines: list, widths=(3,)) -> np.ndarray:
    spaces = set(map(_spaces, lines))
    if len(spaces) != 1 or spaces.pop() + 1 not in widths:
        raise _NotPlain                # not the same count of numbers on every line
    width = _spaces(lines[0]) + 1
    text = b" ".join(lines)
    if text.translate(None, _NUMBER) or b"+e" in text or b"-e" in text:
        raise _NotPlain                # nan / inf / other spellings: the clean-up path
    arr = _parse(text, np.float64)
    if arr.size != width * len(lines):
        raise _NotPlain
    return arr.reshape(-1, width)


def _indices(lines: list, columns: int, dtype) -> np.ndarray:
    text = b" ".join(lines)
    if text.translate(None, _INDEX) or _LONG.search(text):
        raise _NotPlain                # '-' (relative indices), other characters
    arr = _parse(text.replace(b"/", b" "), np.int64)
    if arr.size != columns * len(lines) or arr.max() >= 2**31:
        raise _NotPlain
    return arr.astype(dtype).reshape(-1, columns)


def _parse(text: bytes, dtype) -> np.ndarray:
    """``np.fromstring(text, sep=" ")`` (what trimesh parses OBJ numbers with); a token it
    cannot read makes the file not plain."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(text.decode("ascii"), sep=" ", dtype=dtype)
        except (ValueError, DeprecationWarning):
            raise _NotPlain from None
