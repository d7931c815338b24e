"""Binary PLY without a copy: the vertex and face elements as numpy views of the file's bytes.

The common layout of a scan (a ``vertex`` element of scalar properties holding x, y, z, and a
``face`` element whose one list property holds the same number of indices in every face, next
to scalar properties such as colours) is read with structured dtypes over the bytes already in
memory: positions and faces are strided views, nothing is copied (a 100 MB PLY needs no second
100 MB, and no float64 / int64 copies). :func:`read_views` returns what trimesh's ``load_ply``
would (the same keys, the same values), or None for any other layout (ASCII, texture
coordinates, other elements, faces of different sizes, a length that does not match the
header), which then takes trimesh's path unchanged, errors included.
"""

from __future__ import annotations

import numpy as np

_TYPES = {"char": "i1", "uchar": "u1", "short": "i2", "ushort": "u2", "int": "i4", "int8": "i1",
          "int16": "i2", "int32": "i4", "int64": "i8", "uint": "u4", "uint8": "u1",
          "uint16": "u2", "uint32": "u4", "uint64": "u8", "float": "f4", "float16": "f2",
          "float32": "f4", "float64": "f8", "double": "f8"}
_INDEX_NAMES = ("vertex_index", "vertex_indices")
#: vertex properties trimesh reads as texture coordinates (that path stays trimesh's)
_UV_NAMES = {"texture_u", "texture_v", "u", "v", "s", "t"}
_COLORS = ("red", "green", "blue", "alpha")


def _header(data: bytes):
    """(endian, [(element, count, [(property, dtype or (count dtype, item dtype))])],
    data offset), or None when the header is not plainly a binary PLY's."""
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
                   ["format", "binary_big_endian", "1.0"]):
        return None
    endian = "<" if fmt[1] == "binary_little_endian" else ">"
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
    return endian, elements, nl + 1


def read_views(data: bytes):
    """trimesh-``load_ply``-like keyword dict of views into ``data``, or None (see above)."""
    head = _header(data)
    if head is None:
        return None
    _, elements, offset = head
    names = [e[0] for e in elements]
    if sorted(names) != ["face", "vertex"]:
        return None
    arrays = {}
    for name, count, props in elements:
        if count == 0:
            return None
        lists = [p for p in props if isinstance(p[1], tuple)]
        if name == "vertex":
            if lists or not {"x", "y", "z"} <= {p[0] for p in props}:
                return None
            if _UV_NAMES & {p[0] for p in props}:
                return None
            dt = np.dtype([(p, t) for p, t in props])
        else:
            if len(lists) != 1 or "texcoord" in {p[0] for p in props}:
                return None
            lname, (ct, it) = lists[0]
            if len(props) > 1 and lname not in _INDEX_NAMES:
                return None
            if np.dtype(ct).kind not in "iu" or np.dtype(it).kind not in "iu":
                return None             # float counts / indices: trimesh's path
            # the first face says how many indices every face holds (as trimesh assumes)
            before = np.dtype([(p, t) for p, t in props[:props.index(lists[0])]]).itemsize
            if offset + before + np.dtype(ct).itemsize > len(data):
                return None
            k = int(np.frombuffer(data, dtype=ct, count=1, offset=offset + before)[0])
            if k < 3:
                return None
            dt = np.dtype([(p, t) if not isinstance(t, tuple) else (p, [("n", t[0]),
                                                                         ("i", t[1], (k,))])
                           for p, t in props])
        if offset + count * dt.itemsize > len(data):
            return None
        arrays[name] = (np.frombuffer(data, dtype=dt, count=count, offset=offset), props)
        offset += count * dt.itemsize
    if offset != len(data):
        return None                     # trimesh: "PLY is unexpected length!"
    vert, vprops = arrays["vertex"]
    face, fprops = arrays["face"]
    lname = next(p for p, t in fprops if isinstance(t, tuple))
    if not (face[lname]["n"] == face[lname]["i"].shape[1]).all():
        return None
    out = {"vertices": _columns(vert, ("x", "y", "z")), "faces": face[lname]["i"]}
    vnames = {p for p, _ in vprops}
    if {"nx", "ny", "nz"} <= vnames:
        out["vertex_normals"] = _columns(vert, ("nx", "ny", "nz"))
    for key, arr, props in (("vertex_colors", vert, vprops), ("face_colors", face, fprops)):
        have = [c for c in _COLORS if c in {p for p, _ in props}]
        out[key] = np.column_stack([arr[c] for c in have]) if len(have) >= 3 else None
    return out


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
