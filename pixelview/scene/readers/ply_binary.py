"""Binary PLY without a copy: the vertex and face elements as numpy views of the file's bytes.

The common layout of a scan (a ``vertex`` element of scalar properties holding x, y, z, and a
``face`` element whose one list property holds the same number of indices in every face, next
to scalar properties such as colours) is read with structured dtypes over the bytes already in
memory: positions and faces are strided views, nothing is copied (a 100 MB PLY needs no second
100 MB, and no float64 / int64 copies). Texture coordinates (vertex ``u``/``v``-like pairs or a
face ``texcoord`` list of two per corner) are written into the n x 2 array trimesh makes, a
block of faces at a time; a triangle-strip element (``igea.ply``) is one more view, turned into
triangles by :func:`.trimesh_formats.strips_to_triangles`. An ASCII PLY goes to
:mod:`.ply_ascii`. :func:`read_views` returns what trimesh's ``load_ply`` would (the same keys,
the same values), or None for any other layout (other elements, faces of different sizes, a
length that does not match the header, texture coordinates with a face index out of range),
which then takes trimesh's path unchanged, errors included.
"""

from __future__ import annotations

import numpy as np

from ..normals import blocks
from .ply_ascii import read_ascii
from .ply_fields import COLORS as _COLORS, UV_PAIRS, uvs

_TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2", "int": "i4", "int8": "i1",
          "int16": "i2", "int32": "i4", "int64": "i8", "uint": "u4", "uint8": "u1",
          "uint16": "u2", "uint32": "u4", "uint64": "u8", "float": "f4", "float16": "f2",
          "float32": "f4", "float64": "f8", "double": "f8"}
_INDEX_NAMES = ("vertex_index", "vertex_indices")
#: PLY element names that hold triangle strips
STRIP_ELEMENTS = ("tristrips", "tristrip", "triangle_strips")


def header(data: bytes):
    """(endian, [(element, count, [(property, dtype or (count dtype, item dtype))])],
    data offset), or None when the header is not plainly a PLY's; endian is ``"<"`` or
    ``">"``, or ``"ascii"`` for an ASCII PLY (its types then say little-endian, as
    trimesh's)."""
    end = data.find(b"end_header", 0, 1 << 16)
    nl = data.find(b"\n", end) if end >= 0 else -1
    if nl < 0 or data[end + 10:nl].strip():
        return None
    try:
        lines = [ln.strip() for ln in data[:end].decode("ascii").split("\n")]
    except UnicodeDecodeError:
        return None
    if len(lines) < 2 or lines[0] != "ply" or lines[-1] != "":
        return None
    fmt = lines[1].split()
    if fmt not in (["format", "binary_little_endian", "1.0"],
                   ["format", "binary_big_endian", "1.0"], ["format", "ascii", "1.0"]):
        return None
    endian = ">" if fmt[1] == "binary_big_endian" else "<"
    elements = []
    for line in lines[2:-1]:
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        if words[0] == "element" and len(words) == 3 and words[2].isdigit():
            if any(e[0] == words[1] for e in elements):
                return None
            elements.append((words[1], int(words[2]), []))
        elif words[0] == "property" and elements and len(words) == 3 and words[1] in _TYPES:
            elements[-1][2].append((words[2], endian + _TYPES[words[1]]))
        elif (words[0] == "property" and elements and len(words) == 5 and words[1] == "list"
              and words[2] in _TYPES and words[3] in _TYPES):
            elements[-1][2].append((words[4], (endian + _TYPES[words[2]],
                                               endian + _TYPES[words[3]])))
        else:
            return None
        props = [p[0] for p in elements[-1][2]]
        if len(set(props)) != len(props):
            return None
    return "ascii" if fmt[1] == "ascii" else endian, elements, nl + 1


def read_views(data: bytes):
    """trimesh-``load_ply``-like keyword dict of views into ``data`` (plus ``uvs``, the
    n x 2 float64 texture coordinates trimesh's ``TextureVisuals`` would hold), or None (see
    above). An ASCII PLY is parsed by :mod:`.ply_ascii` instead (its arrays are not views)."""
    head = header(data)
    if head is None:
        return None
    fmt, elements, offset = head
    if fmt == "ascii":
        return read_ascii(data, elements, offset)
    names = {e[0] for e in elements}
    if len(elements) != 2 or "vertex" not in names or not names & {"face", *STRIP_ELEMENTS}:
        return None
    arrays = {}
    for name, count, props in elements:
        dt = _dtype(name, count, props, data, offset)
        if dt is None or offset + count * dt.itemsize > len(data):
            return None
        arrays[name] = (np.frombuffer(data, dtype=dt, count=count, offset=offset), props)
        offset += count * dt.itemsize
    if offset != len(data):
        return None                     # trimesh: "PLY is unexpected length!"
    vert, vprops = arrays.pop("vertex")
    (ename, (face, fprops)), = arrays.items()
    lists = [p for p, t in fprops if isinstance(t, tuple)]
    if not all((face[p]["n"] == face[p]["i"].shape[1]).all() for p in lists):
        return None
    out = {"vertices": _columns(vert, ("x", "y", "z"))}
    if ename != "face":                 # triangle strips (-1 restarts a strip)
        out["strip_faces"] = strips_to_triangles(face[lists[0]]["i"].reshape(-1))
    else:
        out["faces"] = face[lists[0]]["i"]
    vnames = {p for p, _ in vprops}
    if {"nx", "ny", "nz"} <= vnames:
        out["vertex_normals"] = _columns(vert, ("nx", "ny", "nz"))
    for key, arr, props in (("vertex_colors", vert, vprops), ("face_colors", face, fprops)):
        have = [c for c in _COLORS if c in {p for p, _ in props}]
        out[key] = np.column_stack([arr[c] for c in have]) if len(have) >= 3 else None
    if ename != "face":
        out["face_colors"] = None
    texcoord = face["texcoord"]["i"] if "texcoord" in lists else None
    uv = next((pair for pair in UV_PAIRS if set(pair) <= vnames), None)
    if ename == "face" and (texcoord is not None or uv is not None):
        out["uvs"] = uvs(len(vert), out["faces"], texcoord,
                         None if uv is None else (vert[uv[0]], vert[uv[1]]))
        if out["uvs"] is None:
            return None
    return out


def _dtype(name: str, count: int, props: list, data: bytes, offset: int):
    """The structured dtype of one row of element ``name`` (list lengths from its first row,
    as trimesh reads them), or None for a layout left to trimesh."""
    if count == 0:
        return None
    lists = [p for p, t in props if isinstance(t, tuple)]
    if name == "vertex":
        if lists or not {"x", "y", "z"} <= {p for p, _ in props}:
            return None
        return np.dtype([(p, t) for p, t in props])
    if name == "face":
        # the vertex indices, and MeshLab's per-corner texture coordinates beside them
        if not lists or lists[1:] not in ([], ["texcoord"]) or "texcoord" == lists[0]:
            return None
        if len(props) > 1 and lists[0] not in _INDEX_NAMES:
            return None
    elif len(props) != 1 or len(lists) != 1:    # a strip element: its one list
        return None
    fields = []
    for p, t in props:
        if not isinstance(t, tuple):
            fields.append((p, t))
            continue
        ct, it = t
        if np.dtype(ct).kind not in "iu" or (np.dtype(it).kind not in "iu" and p != "texcoord"):
            return None                 # float counts / indices: trimesh's path
        at = offset + (np.dtype(fields).itemsize if fields else 0)
        if at + np.dtype(ct).itemsize > len(data):
            return None
        k = int(np.frombuffer(data, dtype=ct, count=1, offset=at)[0])
        if k < (3 if name == "face" and p != "texcoord" else 1):
            return None
        fields.append((p, [("n", ct), ("i", it, (k,))]))
    k = {p: t[1][2][0] for p, t in fields if p in lists}
    if "texcoord" in k and k["texcoord"] != 2 * k[lists[0]]:
        return None                     # not two per corner: trimesh's other branch
    return np.dtype(fields)


def _columns(rec: np.ndarray, names) -> np.ndarray:
    """``np.column_stack`` of three fields, as a strided view when they lie side by side with
    one dtype (x, y, z of a scan always do)."""
    fields = [rec.dtype.fields[n] for n in names]
    dt = fields[0][0]
    if all(f[0] == dt for f in fields) and all(fields[i][1] == fields[0][1] + i * dt.itemsize
                                                 for i in range(3)):
        return np.ndarray((rec.shape[0], 3), dtype=dt, buffer=rec, offset=fields[0][1],
                          strides=(rec.dtype.itemsize, dt.itemsize))
    return np.column_stack([rec[n] for n in names])


def strips_to_triangles(idx: np.ndarray) -> np.ndarray:
    """Triangle strips separated by negative indices (``-1``) -> m x 3 triangles, the winding
    alternating along each strip, degenerate (repeated-index) triangles dropped: the triangles
    of trimesh's path (strip by strip, in order), computed a block of :data:`pixelview.scene.normals.CHUNK`
    strip positions at a time straight into the output (allocated for the n - 2 triangles a
    strip of n positions can hold, then shrunk in place to those kept: no list of blocks and
    no concatenated copy, the file's strips of 4 bytes a triangle never held twice as 12);
    int32 when every index fits (int64 otherwise)."""
    idx = np.asarray(idx).reshape(-1)
    n = idx.size
    if n < 3:
        return np.zeros((0, 3), dtype=np.int64)
    out_dt = np.int64 if int(idx.max()) >= 2**31 else np.int32
    out = np.empty((n - 2, 3), dtype=out_dt)
    filled, last = 0, -1                # triangles written; the last cut before the block
    for s, e in blocks(n - 2):
        x = idx[s:e + 2].astype(np.int64)
        cut = x < 0
        lc = np.maximum.accumulate(np.where(cut, np.arange(s, s + len(x)), last))
        last = int(lc[e - s - 1])
        t = e - s
        ok = ~(cut[:t] | cut[1:t + 1] | cut[2:t + 2])
        odd = ((np.arange(s, e) - lc[:t] - 1) & 1).astype(bool)
        a, b, c = x[:t], x[1:t + 1], x[2:t + 2]
        ok &= (a != b) & (b != c) & (a != c)
        k = int(np.count_nonzero(ok))
        dst = out[filled:filled + k]
        dst[:, 0] = np.where(odd, b, a)[ok]
        dst[:, 1] = np.where(odd, a, b)[ok]
        dst[:, 2] = c[ok]
        filled += k
        del dst
    out.resize((filled, 3), refcheck=False)     # in place: the unused tail is given back
    return out
