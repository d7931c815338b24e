"""glTF accessors (strided, normalised, sparse) and Draco-compressed primitives, bounds-checked.

Every offset, stride and count comes from untrusted JSON and is checked against the real buffer
lengths before numpy touches a byte; a bad accessor raises :class:`~pixelview.scene.readers.gltf.document.Bad`.
Sparse accessors are applied (``trimesh`` ignores them): the dense data, or zeros when there is
no ``bufferView``, with ``sparse.values`` written at ``sparse.indices``.
"""

from __future__ import annotations

import numpy as np

from .document import MAX_COUNT, MAX_ZERO_COUNT, Bad, Doc, hkey, is_int

# componentType -> (dtype, divisor for normalised values, signed)
COMPONENTS = {
    5120: (np.dtype("<i1"), 127.0),
    5121: (np.dtype("<u1"), 255.0),
    5122: (np.dtype("<i2"), 32767.0),
    5123: (np.dtype("<u2"), 65535.0),
    5125: (np.dtype("<u4"), 4294967295.0),
    5126: (np.dtype("<f4"), None),
}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
INDEX_TYPES = (5121, 5123, 5125)


def buffer_view(doc: Doc, index, what: str) -> tuple[bytes, int, int, int | None]:
    """(buffer bytes, start offset, length, byteStride or None) of bufferView ``index``."""
    v = doc.item("bufferViews", index, f"{what} bufferView")
    vw = f"bufferView {int(index)}"
    b = Doc.int_field(v, "buffer", vw)
    if b >= len(doc.buffers):
        raise Bad(f"{vw}: buffer {b} out of range ({len(doc.buffers)} buffers)")
    off = Doc.int_field(v, "byteOffset", vw, default=0)
    length = Doc.int_field(v, "byteLength", vw, lo=1)
    stride = v.get("byteStride")
    if stride is not None:
        stride = Doc.int_field(v, "byteStride", vw, lo=1, hi=252)
    buf = doc.buffers[b]
    if off + length > len(buf):
        raise Bad(f"{vw}: bytes {off}..{off + length} exceed buffer {b} ({len(buf)} bytes)")
    return buf, off, length, stride


def _dense(buf, start, view_len, acc_off, count, dtype, width, stride, what):
    elem = dtype.itemsize * width
    step = stride or elem
    if step < elem:
        raise Bad(f"{what}: byteStride {step} is smaller than one element ({elem} bytes)")
    need = acc_off + (count - 1) * step + elem
    if need > view_len:
        raise Bad(f"{what}: {count} elements need {need} bytes, bufferView has {view_len}")
    base = start + acc_off
    if step == elem:
        return np.frombuffer(buf, dtype=dtype, count=count * width, offset=base).reshape(
            count, width)
    raw = np.frombuffer(buf, dtype=np.uint8, count=need - acc_off, offset=base)
    rows = np.lib.stride_tricks.as_strided(raw, shape=(count, elem), strides=(step, 1))
    return np.ascontiguousarray(rows).view(dtype).reshape(count, width)


def read_accessor(doc: Doc, index, what: str, *, types=("SCALAR", "VEC2", "VEC3", "VEC4"),
                  components=tuple(COMPONENTS), normalize: bool = True) -> np.ndarray:
    """Accessor ``index`` as a ``count x width`` array: float64 (normalised integers divided,
    when ``normalize``) or, for index accessors (``components`` all integer and
    ``normalize=False``), int64. Cached."""
    key = ("acc", hkey(index), normalize, types, components)
    if key in doc.cache:
        return doc.cache[key]
    a = doc.item("accessors", index, what)
    aw = f"{what} accessor {int(index)}"
    ctype = Doc.int_field(a, "componentType", aw, lo=0)
    if ctype not in COMPONENTS:
        raise Bad(f"{aw}: unknown componentType {ctype}")
    if ctype not in components:
        raise Bad(f"{aw}: componentType {ctype} not allowed here")
    atype = a.get("type")
    if not isinstance(atype, str) or atype not in WIDTH or atype not in types:
        raise Bad(f"{aw}: type {atype!r} not allowed here (expected {'/'.join(types)})")
    dtype, div = COMPONENTS[ctype]
    width = WIDTH[atype]
    count = Doc.int_field(a, "count", aw, lo=1, hi=MAX_COUNT)
    acc_off = Doc.int_field(a, "byteOffset", aw, default=0)
    if "bufferView" in a:
        buf, start, vlen, stride = buffer_view(doc, a["bufferView"], aw)
        data = _dense(buf, start, vlen, acc_off, count, dtype, width, stride, aw)
        data = data.astype(np.float64 if normalize or ctype == 5126 else np.int64)
    else:
        if count > MAX_ZERO_COUNT:
            raise Bad(f"{aw}: {count} elements without a bufferView (limit {MAX_ZERO_COUNT})")
        data = np.zeros((count, width), dtype=np.float64 if normalize or ctype == 5126
                        else np.int64)
    sparse = a.get("sparse")
    if sparse is not None:
        _apply_sparse(doc, sparse, data, dtype, width, count, aw)
    if normalize and div is not None and a.get("normalized") is True:
        data = np.maximum(data / div, -1.0)
    doc.cache[key] = data
    return data


def _apply_sparse(doc, sparse, data, dtype, width, count, aw):
    if not isinstance(sparse, dict):
        raise Bad(f"{aw}: 'sparse' is not an object")
    n = Doc.int_field(sparse, "count", f"{aw} sparse", lo=1, hi=count)
    ind = sparse.get("indices")
    val = sparse.get("values")
    if not isinstance(ind, dict) or not isinstance(val, dict):
        raise Bad(f"{aw}: sparse 'indices'/'values' missing")
    ict = Doc.int_field(ind, "componentType", f"{aw} sparse indices")
    if ict not in INDEX_TYPES:
        raise Bad(f"{aw}: sparse indices componentType {ict} is not an unsigned integer")
    idt = COMPONENTS[ict][0]
    buf, start, vlen, _ = buffer_view(doc, ind.get("bufferView"), f"{aw} sparse indices")
    idx = _dense(buf, start, vlen, Doc.int_field(ind, "byteOffset", aw, default=0), n, idt, 1,
                 None, f"{aw} sparse indices").ravel().astype(np.int64)
    if idx.size and (idx.max() >= count):
        raise Bad(f"{aw}: sparse index {int(idx.max())} out of range ({count} elements)")
    buf, start, vlen, _ = buffer_view(doc, val.get("bufferView"), f"{aw} sparse values")
    vals = _dense(buf, start, vlen, Doc.int_field(val, "byteOffset", aw, default=0), n, dtype,
                  width, None, f"{aw} sparse values")
    data[idx] = vals


def read_indices(doc: Doc, index, what: str) -> np.ndarray:
    """An index accessor as a flat int64 array (unsigned SCALAR only)."""
    return read_accessor(doc, index, what, types=("SCALAR",), components=INDEX_TYPES,
                         normalize=False).ravel()


def decode_draco(doc: Doc, ext: dict, attributes: dict, what: str):
    """``(faces (m x 3) int64, {semantic: array})`` of a KHR_draco_mesh_compression primitive.

    Integer attributes (colours, quantised UVs) are normalised when the primitive's accessor for
    that semantic says ``normalized``, as the extension specifies."""
    import DracoPy  # heavy: DracoPy

    if not isinstance(ext, dict):
        raise Bad(f"{what}: KHR_draco_mesh_compression is not an object")
    vi = ext.get("bufferView")
    dattr = ext.get("attributes")
    if not isinstance(dattr, dict):
        raise Bad(f"{what}: Draco 'attributes' missing")
    key = ("draco", hkey(vi))
    if key not in doc.cache:
        buf, start, length, _ = buffer_view(doc, vi, f"{what} Draco")
        try:
            doc.cache[key] = DracoPy.decode(bytes(buf[start:start + length]))
        except Exception as e:
            raise Bad(f"{what}: Draco data does not decode ({type(e).__name__})") from None
    mesh = doc.cache[key]
    faces = getattr(mesh, "faces", None)
    if faces is None or len(faces) == 0:
        raise Bad(f"{what}: Draco data holds no triangles")
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    out = {}
    for sem, uid in dattr.items():
        if not isinstance(uid, int) or isinstance(uid, bool):
            raise Bad(f"{what}: Draco attribute id for {sem!r} is not an integer")
        att = mesh.get_attribute_by_unique_id(uid)
        if att is None:
            raise Bad(f"{what}: Draco attribute {uid} ({sem}) not in the compressed data")
        arr = np.asarray(att["data"])
        arr = arr.reshape(arr.shape[0], -1)
        if arr.dtype.kind in "iu":
            div = None
            acc = attributes.get(sem)
            try:
                a = doc.item("accessors", acc, f"{what} {sem}")
                ct = a.get("componentType")
                if a.get("normalized") is True and is_int(ct):
                    div = COMPONENTS.get(int(ct), (None, None))[1]
            except Bad:
                pass
            arr = arr.astype(np.float64) / div if div else arr.astype(np.float64)
        out[sem] = arr.astype(np.float64)
    return faces, out
