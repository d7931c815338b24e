"""The OBJ of a scanner or a mesh tool, parsed in blocks (issues 14 and 23: a 100 MB OBJ in
bounded memory).

A file of ``v x y z`` (or ``v x y z r g b``: vertex colours), ``vt``, ``vn`` and ``f`` lines
(indices written alike in every face: ``a b c``, ``a/t``, ``a//n`` or ``a/t/n``, the same number
of corners; positive, or negative = relative to the lines read so far), comment lines, blank
lines, ``o`` / ``g`` / ``s`` statements and ``mtllib`` / ``usemtl``, in ASCII with ``\n`` or
``\r\n`` line ends, is read here 256 KiB at a time straight into preallocated float64 / int
arrays: no decoded copy of the text, no clean-up passes over it, no token lists of the whole
file. It gives what :func:`.obj.read_obj`'s trimesh path gives for such a file: the same values,
parsed by the same ``np.fromstring``; relative indices made absolute as its careful path does
(a file that has them and also a face looking past the vertices read so far keeps that path,
which drops such faces); the faces grouped by ``usemtl`` material in trimesh's order (its
``_group_by``, the groups popped from the end) under the names its ``load_obj`` gives them
(``unique_name``, the material objects of its ``parse_mtl``); each group's faces split by
trimesh's own ``_parse_faces_vectorized`` and its vertices unmerged by its ``unmerge_faces``
steps (:mod:`.obj_unmerge`) where UVs or normals differ; the ``o`` name trimesh would pick;
unreferenced vertices removed as trimesh does. A v / f mesh keeps int32 faces and no other
copy. Tabs, repeated blanks, indentation and comments after a statement are cleaned up block
by block as the old path cleans the whole text (:mod:`.obj_blocks`); names are decoded as it
decodes them (UTF-8 or a one-byte code page). Anything else (zero / out-of-range indices,
polygons of mixed sizes, a word other than a number or nan / inf (MSVC's ``1.#IND`` are made nan /
inf first, as the old path does), UTF-16, any other statement) returns None
and takes the old path, unchanged.
"""

from __future__ import annotations

import re
import warnings

import numpy as np

from . import obj_blocks
from .obj_unmerge import visual, with_attributes

#: bytes of text parsed at a time (cut at a line end)
BLOCK = 1 << 18
_NUMBER = b"0123456789eE.+- "
_INDEX = b"0123456789 /-"
_DIGITS = b"0123456789"
_LONG = re.compile(rb"\d{11}")     # an index past int32 (or an overflow of int64)
#: nan / inf / infinity in any case, signed or not: the old path keeps them (``float`` reads
#: them) and trimesh's ``np.fromstring`` reads them as this parser does
#: (a whole word: anchored on both sides, so the scan stays linear in a long digit run)
_SPELLED = re.compile(rb"(?i)(?<![^ ])[+-]?(?:nan|infinity|inf)(?![^ ])")


class _NotPlain(Exception):
    pass


def read_plain(owned: list):
    """``(geometry, libraries, material names)`` or None (see the module doc).
    ``geometry``: ``[(name, mesh)]`` as trimesh's ``load_obj`` (``group_material=True``)
    gives them for the file, one mesh per ``usemtl`` material in its order: ``vertices``
    (float64) and ``faces`` (int32 for a v / f file), with ``vt`` / ``vn`` indices also
    ``vertex_normals``, with colours ``vertex_colors``, and its ``visual``. ``libraries``: the
    ``mtllib`` lines as written; ``material names``: every ``usemtl`` name, sorted.

    ``owned``: a one-element list holding the file's bytes. When the file is plain the bytes
    are taken out of it and freed once parsed (before the vertices are unmerged); when it is
    not, they are put back for the other path."""
    data = owned.pop()
    try:
        parsed = _read(data)
    except Exception:              # _NotPlain, or anything unforeseen: the other path decides
        owned.append(data)
        return None
    del data
    geometry, libs, used = parsed
    for i, (name, g) in enumerate(geometry):
        if isinstance(g, tuple):
            geometry[i] = (name, with_attributes(*g))
    return geometry, libs, used


class _Arrays:
    """A preallocated n x k array filled block by block (k from the first line); ``split``:
    the widths at which the columns go into arrays of their own instead (``v x y z r g b``:
    positions and colours apart, so no n x 6 array is held and copied apart later)."""

    def __init__(self, count: int, split: tuple = ()):
        self.count, self.filled, self.arrays, self.split = count, 0, None, split

    def add(self, rows: np.ndarray) -> None:
        k = rows.shape[1]
        if self.arrays is None:
            widths = (3, k - 3) if k in self.split else (k,)
            self.arrays = [np.empty((self.count, w), dtype=rows.dtype) for w in widths]
        if k != sum(a.shape[1] for a in self.arrays) or self.filled + len(rows) > self.count:
            raise _NotPlain            # rows of different widths: trimesh's slow loop
        col = 0
        for a in self.arrays:
            a[self.filled:self.filled + len(rows)] = rows[:, col:col + a.shape[1]]
            col += a.shape[1]
        self.filled += len(rows)

    def done(self) -> list:
        """The arrays (one, or the split ones; ``[None]`` when no row was added)."""
        if self.filled != self.count:
            raise _NotPlain
        return self.arrays or [None]


class _Lines:
    """What the statements of the file so far say: counts of v / vt / vn / f lines, the
    ``usemtl`` switches (face count, name), the ``mtllib`` lines, the mesh's ``o`` name."""

    def __init__(self, encoding: str):
        self.encoding = encoding
        self.v = self.vt = self.vn = self.f = 0
        self.switches, self.libs = [], []
        self.name, self.starter = None, False     # the first o/g/s/f/usemtl names the mesh

    def read(self, lines: list) -> list:
        """Checks and counts ``lines`` (one block); the (v, vt, vn) counts before each face."""
        bases = []
        for ln in lines:
            head = ln[:2]
            if head == b"v ":
                self.v += 1
            elif head == b"f ":
                bases.append((self.v, self.vt, self.vn))
                self.f += 1
                self.starter = True
            elif head in (b"vt", b"vn"):
                if ln[2:3] != b" ":
                    raise _NotPlain
                if head == b"vt":
                    self.vt += 1
                else:
                    self.vn += 1
            elif not ln or ln[:1] == b"#":
                continue
            elif b"#" in ln:
                raise _NotPlain        # a comment after a statement: the clean-up path
            elif ln[:7] == b"usemtl ":
                self.switches.append((self.f, obj_blocks.name(ln[7:], self.encoding)))
                self.starter = True
            elif ln[:7] == b"mtllib ":
                continue               # read from the raw block (_read)
            elif head not in (b"o ", b"g ", b"s "):
                raise _NotPlain
            elif not self.starter:
                self.starter = True
                if head == b"o ":
                    self.name = obj_blocks.name(ln[2:], self.encoding).strip() or None
                    if self.name is None:
                        raise _NotPlain
        return bases


def _read(data: bytes):
    if b"\0" in data or b"\\" in data or data.count(b"\r") != data.count(b"\r\n"):
        raise _NotPlain
    if obj_blocks.msvc_numbers(data) and not data.isascii():
        raise _NotPlain                # the old path's \w around 1.#IND is Unicode's
    encoding = obj_blocks.encoding(data, BLOCK)
    if encoding is None:
        raise _NotPlain
    start = obj_blocks.bom(data)       # a UTF-8 BOM: the text after it
    rough = obj_blocks.irregular(data) or start > 0
    count = dict.fromkeys((b"v", b"vt", b"vn", b"f"), 0)
    for _, block in (_blocks(data, True, start) if rough else [(None, data)]):
        for key in (b"mtllib", b"usemtl"):
            if block.count(key) != block.count(b"\n" + key + b" ") + block.startswith(key + b" "):
                raise _NotPlain        # the word elsewhere than starting a statement
        for k in count:
            count[k] += block.count(b"\n" + k + b" ") + block.startswith(k + b" ")
        del block
    if not count[b"v"] or not count[b"f"]:
        raise _NotPlain
    arrays = {k: _Arrays(n, (6,) if k == b"v" else ()) for k, n in count.items()}
    skeleton = sample = kinds = None   # every face line alike: digits apart, the same text
    state = _Lines(encoding)
    relative = forward = False         # '-' indices; an index past the vertices read so far
    for raw, block in _blocks(data, rough, start):
        state.libs += obj_blocks.libraries(raw, encoding)
        del raw
        if (b"  " in block or b" \n" in block or b"\n " in block or block.startswith(b" ")
                or block.endswith(b" ") or b"/ " in block or b" /" in block
                or b"/\n" in block or block.endswith(b"/") or b"///" in block):
            raise _NotPlain            # irregular blanks / slashes: the clean-up path
        lines = block.split(b"\n")
        del block
        sel = {k: [ln[len(k) + 1:] for ln in lines if ln[:len(k) + 1] == k + b" "]
               if count[k] else [] for k in (b"v", b"vt", b"vn", b"f")}
        bases = state.read(lines)
        del lines
        for k in (b"v", b"vt", b"vn"):
            if sel[k]:
                arrays[k].add(_numbers(sel[k], {b"v": (3, 6), b"vt": (2, 3), b"vn": (3,)}[k]))
        fl = sel.pop(b"f")
        del sel
        if fl:
            if skeleton is None:
                skeleton, sample = _skeleton(fl[0]), fl[0].decode("ascii")
                kinds = [j for tok in sample.split() for j, p in enumerate(tok.split("/")) if p]
            if set(map(_skeleton, fl)) != {skeleton}:
                raise _NotPlain        # polygons of different sizes or index forms
            idx = _indices(fl, len(kinds))
            del fl
            base = np.asarray(bases, dtype=np.int64)[:, kinds]
            neg = idx < 0
            if neg.any():              # relative: -1 is the last vertex read before the face
                relative = True
                idx[neg] += base[neg] + 1
            forward = forward or bool((idx > base).any())
            if idx.max() >= 2**31:
                raise _NotPlain
            del base, neg
            arrays[b"f"].add(idx.astype(np.int32 if b"/" not in skeleton else np.int64))
            del idx
    if relative and forward:
        raise _NotPlain                # the careful path drops faces that look ahead
    (vt,), (vn,), (f,) = (arrays[k].done() for k in (b"vt", b"vn", b"f"))
    v, vc = (arrays[b"v"].done() + [None])[:2]   # v x y z r g b: trimesh's vertex colours
    if f.shape[1] < 3 or f.min() < 1:
        raise _NotPlain                # zero (or too far back): the careful path drops them
    used = sorted({name for _, name in state.switches})
    groups = _groups(f, state.switches)
    geometry, names = [], {}
    materials = _materials(used)
    for material, rows in reversed(groups):   # trimesh pops its groups from the end
        if len(materials) > 1 and material is not None:
            name = material
        else:
            name = state.name or "geometry"
        name = _unique(name, names)
        faces = f if rows is None else f[rows]
        mat = materials.get(material)
        if b"/" in skeleton:
            geometry.append((name, _split_faces(v, vt, vn, vc, faces, sample, mat)))
        else:
            geometry.append((name, _vertex_faces(v, vc, faces, mat)))
    return geometry, state.libs, used


def _blocks(data: bytes, rough: bool, pos: int = 0):
    """(raw, regular) blocks of about :data:`BLOCK` bytes cut at line ends, ``\\n`` line ends,
    from ``pos``; regular is the raw block itself unless ``rough``."""
    while pos < len(data):
        end = data.find(b"\n", pos + BLOCK)
        end = len(data) if end < 0 else end + 1
        raw = data[pos:end].replace(b"\r\n", b"\n")
        pos = end
        yield raw, (obj_blocks.regular(raw) if rough else raw)
        del raw


def _groups(f: np.ndarray, switches: list) -> list:
    """[(material or None, face rows or None for all)] in the order of each material's first
    face (trimesh's ``_group_by`` of its ``usemtl`` chunks)."""
    bounds = [(0, None)] + switches
    runs = {}
    for (s, name), (e, _) in zip(bounds, bounds[1:] + [(len(f), None)]):
        if e > s:
            runs.setdefault(name, []).append(np.arange(s, e))
    if len(runs) == 1 and sum(map(len, next(iter(runs.values())))) == len(f):
        return [(next(iter(runs)), None)]
    return [(name, np.concatenate(r)) for name, r in runs.items()]


def _materials(used: list) -> dict:
    """The materials trimesh's ``load_obj`` makes of the synthetic library that names every
    ``usemtl`` material (:func:`.obj._trimesh_parse`)."""
    if not used:
        return {}
    from trimesh.exchange.obj import parse_mtl  # heavy: trimesh
    from trimesh.visual.material import SimpleMaterial  # heavy: trimesh

    text = "".join(f"newmtl {n}\nKd 1 1 1\n" for n in used).encode("utf-8")
    return {k: SimpleMaterial(**kw) for k, kw in parse_mtl(text).items()}


def _unique(name: str, taken: dict) -> str:
    from trimesh.util import unique_name  # heavy: trimesh

    name = unique_name(name, taken)
    taken[name] = True
    return name


def _vertex_faces(v, vc, f, material) -> dict:
    """A v / f mesh as trimesh's ``load_obj`` leaves it: only the vertices the faces use, in
    file order (int32 faces kept)."""
    if f.max() > len(v):
        raise _NotPlain                # out of range: the careful path drops them
    f -= 1                             # in place: a group's rows are already a copy
    used = np.zeros(len(v), dtype=bool)
    used[f] = True
    if not used.all():
        remap = np.cumsum(used, dtype=f.dtype) - 1
        f = remap[f]
        v = v[used]
        vc = None if vc is None else vc[used]
    # copies, as trimesh's v[mask_v]: the n x 6 array of coloured vertex lines can go
    g = {"vertices": v if v.base is None else v.copy(), "faces": f}
    if vc is not None:
        g["vertex_colors"] = vc if vc.base is None else vc.copy()
    if material is not None:
        g["visual"] = visual(None, material, len(v))
    return g


def _split_faces(v, vt, vn, vc, array, sample: str, material) -> tuple:
    """The face rows of one mesh split into vertex / UV / normal indices by trimesh's own
    function, every index checked (before the file's bytes are let go: a file that fails here
    still takes the other path); the arguments of :func:`.obj_unmerge.with_attributes`."""
    from trimesh.exchange.obj import _parse_faces_vectorized  # heavy: trimesh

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
    return v, vt, vn, vc, faces, faces_tex, faces_norm, material


def _skeleton(line: bytes) -> bytes:
    return line.translate(None, _DIGITS + b"-")


def _spaces(line: bytes) -> int:
    return line.count(b" ")


def _numbers(lines: list, widths=(3,)) -> np.ndarray:
    spaces = set(map(_spaces, lines))
    if len(spaces) != 1 or spaces.pop() + 1 not in widths:
        raise _NotPlain                # not the same count of numbers on every line
    width = _spaces(lines[0]) + 1
    text = b" ".join(lines)
    if b"+e" in text or b"-e" in text:
        raise _NotPlain                # trimesh's replace of them: the clean-up path
    if text.translate(None, _NUMBER) and _SPELLED.sub(b"", text).translate(None, _NUMBER):
        raise _NotPlain                # other words: the clean-up path makes them nan
    arr = _parse(text, np.float64)
    if arr.size != width * len(lines):
        raise _NotPlain
    return arr.reshape(-1, width)


def _indices(lines: list, columns: int) -> np.ndarray:
    text = b" ".join(lines)
    if text.translate(None, _INDEX) or _LONG.search(text):
        raise _NotPlain                # other characters, or an index past int32
    arr = _parse(text.replace(b"/", b" "), np.int64)
    if arr.size != columns * len(lines):
        raise _NotPlain
    return arr.reshape(-1, columns)


def _parse(text: bytes, dtype) -> np.ndarray:
    """``np.fromstring(text, sep=" ")`` (what trimesh parses OBJ numbers with); a token it
    cannot read makes the file not plain."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            return np.fromstring(text.decode("ascii"), sep=" ", dtype=dtype)
        except (ValueError, DeprecationWarning):
            raise _NotPlain from None
