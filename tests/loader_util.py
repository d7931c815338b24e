"""Helpers for the loader tests: build small glTF/GLB files from numpy arrays, PNG bytes, and the
path of the shared real-file corpus."""

from __future__ import annotations

import io
import json
import struct
from pathlib import Path

import numpy as np

from pixelview.testing.testdata import models_dir

#: the shared corpus (``pixelview.testing.testdata``: ../shared/testdata beside the repository
#: or $PIXELVIEW_TESTDATA)
MODELS = models_dir()


def model(rel: str) -> Path:
    """A file of the shared corpus (tests using it skip when the corpus is absent)."""
    import pytest

    p = MODELS / rel
    if not p.exists():
        pytest.skip(f"test corpus file {p} not present")
    return p


def png_bytes(w=4, h=4, color=(255, 0, 0, 255), rows=None) -> bytes:
    from PIL import Image

    if rows is not None:
        img = Image.fromarray(np.asarray(rows, dtype=np.uint8), "RGBA")
    else:
        img = Image.new("RGBA", (w, h), color)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def png_claiming(w: int, h: int) -> bytes:
    """A tiny valid-looking PNG whose IHDR claims ``w x h`` pixels (a decompression bomb)."""
    import zlib

    data = bytearray(png_bytes(2, 2))
    # IHDR chunk starts at byte 8: length(4) type(4) width(4) height(4) ...
    struct.pack_into(">II", data, 16, w, h)
    crc = zlib.crc32(bytes(data[12:29])) & 0xFFFFFFFF
    struct.pack_into(">I", data, 29, crc)
    return bytes(data)


class GltfBuilder:
    """Accumulates buffer data and JSON; ``write_gltf``/``write_glb`` save it."""

    def __init__(self):
        self.bin = bytearray()
        self.tree = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": []}],
                     "nodes": [], "meshes": [], "accessors": [], "bufferViews": [],
                     "buffers": []}

    def view(self, data: bytes, stride=None) -> int:
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            v["byteStride"] = stride
        self.bin += data
        self.tree["bufferViews"].append(v)
        return len(self.tree["bufferViews"]) - 1

    def accessor(self, arr, ctype=5126, atype=None, normalized=False, **extra) -> int:
        dt = {5126: "<f4", 5125: "<u4", 5123: "<u2", 5121: "<u1", 5122: "<i2", 5120: "<i1"}[ctype]
        a = np.ascontiguousarray(arr, dtype=dt)
        if a.ndim == 1:
            a = a.reshape(-1, 1)
        atype = atype or ("SCALAR" if a.shape[1] == 1 else f"VEC{a.shape[1]}")
        acc = {"bufferView": self.view(a.tobytes()), "componentType": ctype, "type": atype,
               "count": int(a.shape[0])}
        if normalized:
            acc["normalized"] = True
        acc.update(extra)
        self.tree["accessors"].append(acc)
        return len(self.tree["accessors"]) - 1

    def mesh(self, positions, indices=None, mode=4, normals=None, uvs=None, colors=None,
             material=None, attributes=None, **prim_extra) -> int:
        attrs = {"POSITION": self.accessor(positions)}
        if normals is not None:
            attrs["NORMAL"] = self.accessor(normals)
        if uvs is not None:
            attrs["TEXCOORD_0"] = self.accessor(uvs)
        if colors is not None:
            attrs["COLOR_0"] = self.accessor(colors)
        attrs.update(attributes or {})
        prim = {"attributes": attrs, "mode": mode}
        if indices is not None:
            prim["indices"] = self.accessor(np.asarray(indices).ravel(), ctype=5125)
        if material is not None:
            prim["material"] = material
        prim.update(prim_extra)
        self.tree["meshes"].append({"primitives": [prim]})
        return len(self.tree["meshes"]) - 1

    def node(self, mesh=None, root=True, **fields) -> int:
        n = dict(fields)
        if mesh is not None:
            n["mesh"] = mesh
        self.tree["nodes"].append(n)
        i = len(self.tree["nodes"]) - 1
        if root:
            self.tree["scenes"][0]["nodes"].append(i)
        return i

    def material(self, **fields) -> int:
        self.tree.setdefault("materials", []).append(fields)
        return len(self.tree["materials"]) - 1

    def image_texture(self, png: bytes | None = None, uri: str | None = None) -> int:
        img = {"uri": uri} if uri is not None else {"bufferView": self.view(png),
                                                     "mimeType": "image/png"}
        self.tree.setdefault("images", []).append(img)
        self.tree.setdefault("textures", []).append({"source": len(self.tree["images"]) - 1})
        return len(self.tree["textures"]) - 1

    def _finish(self, bin_uri=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        buf = {"byteLength": len(self.bin)}
        if bin_uri:
            buf["uri"] = bin_uri
        tree = json.loads(json.dumps(self.tree))
        tree["buffers"] = [buf] + tree["buffers"][1:]
        return tree

    def write_gltf(self, path: Path, bin_name: str = None) -> Path:
        path = Path(path)
        bin_name = bin_name or path.stem + ".bin"
        tree = self._finish(bin_name)
        path.write_text(json.dumps(tree))
        (path.parent / bin_name).write_bytes(bytes(self.bin))
        return path

    def write_glb(self, path: Path, tree=None) -> Path:
        tree = tree or self._finish()
        return write_glb(path, tree, bytes(self.bin))


def write_glb(path, tree: dict, binary: bytes = b"") -> Path:
    js = json.dumps(tree).encode("utf-8")
    js += b" " * (-len(js) % 4)
    binary = binary + b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
    if binary:
        chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    data = struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks
    Path(path).write_bytes(data)
    return Path(path)


def read_glb(path) -> tuple[dict, bytes]:
    data = Path(path).read_bytes()
    jl = struct.unpack_from("<I", data, 12)[0]
    tree = json.loads(data[20:20 + jl])
    off = 20 + jl
    binary = b""
    if off + 8 <= len(data):
        bl = struct.unpack_from("<I", data, off)[0]
        binary = data[off + 8: off + 8 + bl]
    return tree, binary


def cube():
    """8 corners and 12 outward triangles of the unit cube centred on the origin."""
    v = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def wavy_grid(nx: int = 1001, ny: int = 801):
    """An (nx - 1) x (ny - 1) grid of quads on a gentle sine surface, two triangles each
    (1001 x 801 points: the 1.6M-triangle mesh of the big-mesh test and scripts/loader_bench)."""
    x, y = np.meshgrid(np.linspace(0, 10, nx), np.linspace(0, 8, ny))
    z = 0.3 * np.sin(x) * np.cos(y)
    v = np.c_[x.ravel(), y.ravel(), z.ravel()].astype(np.float32)
    i = np.arange(nx * ny).reshape(ny, nx)
    a, b, c, d = i[:-1, :-1], i[:-1, 1:], i[1:, :-1], i[1:, 1:]
    f = np.c_[np.c_[a.ravel(), b.ravel(), d.ravel()],
              np.c_[a.ravel(), d.ravel(), c.ravel()]].reshape(-1, 3)
    return v, f
