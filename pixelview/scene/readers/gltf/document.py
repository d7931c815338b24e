"""glTF 2.0 / GLB: the document (container, validation, buffers) and checked JSON access.

pixelview reads glTF itself instead of through ``trimesh.exchange.gltf``: trimesh ignores sparse
accessors, returns zeros for Draco meshes, drops ``TRIANGLE_FAN`` and ``TEXCOORD_1``, quantises
``COLOR_0`` and ``baseColorFactor`` to 8 bits, ignores ``KHR_texture_transform``, fails with raw
``IndexError``/``AssertionError`` on broken files and reads any URI its resolver allows. Here every
field of the (untrusted) JSON is type- and range-checked before use, and every referenced file
goes through :class:`~pixelview.scene.readers.resolve.SafeResolver` (model folder only, no network).

Fatal problems (container, JSON, version, a required extension we lack, a missing or refused
buffer) raise ``LoadError``; a broken primitive, node or texture is skipped with a warning.
"""

from __future__ import annotations

import json
import re
import struct

from ..resolve import ResolveError, decode_data_uri, is_data_uri

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942

#: Extensions a file may list in ``extensionsRequired`` (implemented here).
SUPPORTED_REQUIRED = frozenset({
    "KHR_draco_mesh_compression",   # decoded with DracoPy
    "KHR_texture_transform",        # applied to the UVs
    "KHR_mesh_quantization",        # integer / normalised attributes are read generically
})

#: Largest number of elements one accessor may have (2**28: 4 GiB of float32 VEC4).
MAX_COUNT = 1 << 28
#: Largest bufferless (all-zero) accessor, which costs memory without costing file bytes.
MAX_ZERO_COUNT = 1 << 22


class Bad(Exception):
    """A broken element inside the file: the primitive/node/texture using it is skipped."""


def is_int(v) -> bool:
    return (isinstance(v, int) and not isinstance(v, bool)) or (
        isinstance(v, float) and v.is_integer() and abs(v) < 2**62)


class Doc:
    """The parsed JSON of one glTF file, with checked accessors for its parts."""

    def __init__(self, ctx, tree: dict, bin_chunk: bytes | None):
        self.ctx = ctx
        self.tree = tree
        self.bin_chunk = bin_chunk
        self.buffers: list[bytes] = []
        self.cache: dict = {}

    # -- checked access to the JSON ---------------------------------------------------------
    def array(self, name: str) -> list:
        v = self.tree.get(name, [])
        if not isinstance(v, list):
            self.ctx.fail(f"'{name}' is a {type(v).__name__}, not an array"
                          + (" (glTF 1.0 layout?)" if isinstance(v, dict) else ""))
        return v

    def item(self, name: str, index, what: str = "") -> dict:
        """``tree[name][index]``, checked; raises Bad."""
        arr = self.array(name)
        if not is_int(index):
            raise Bad(f"{what or name} index {index!r} is not an integer")
        index = int(index)
        if not 0 <= index < len(arr):
            raise Bad(f"{what or name} index {index} out of range ({len(arr)} {name})")
        v = arr[index]
        if not isinstance(v, dict):
            raise Bad(f"{name}[{index}] is not an object")
        return v

    @staticmethod
    def int_field(obj: dict, key: str, what: str, default=None, lo: int = 0,
                  hi: int | None = None) -> int:
        v = obj.get(key, default)
        if v is None:
            raise Bad(f"{what}: '{key}' missing")
        if not is_int(v):
            raise Bad(f"{what}: '{key}' = {_short(v)} is not an integer")
        v = int(v)
        if v < lo or (hi is not None and v > hi):
            raise Bad(f"{what}: '{key}' = {v} out of range")
        return v

    @staticmethod
    def numbers(obj: dict, key: str, n: int, default, what: str) -> list:
        v = obj.get(key, None)
        if v is None:
            return list(default)
        if (not isinstance(v, list) or len(v) != n
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise Bad(f"{what}: '{key}' is not {n} numbers")
        return [float(x) for x in v]

    @staticmethod
    def obj_field(obj: dict, key: str) -> dict:
        v = obj.get(key, {})
        return v if isinstance(v, dict) else {}


def hkey(v):
    """A hashable cache key for an index read from the JSON (which may be any JSON value)."""
    return int(v) if is_int(v) else repr(v)[:60]


def _short(v) -> str:
    s = repr(v)
    return s if len(s) <= 40 else s[:37] + "..."


def parse_container(ctx, data: bytes) -> tuple[dict, bytes | None]:
    """(JSON tree, BIN chunk or None) of a .gltf or .glb file's bytes."""
    if data[:4] == GLB_MAGIC:
        return _parse_glb(ctx, data)
    if ctx.path.suffix.lower() == ".glb":
        ctx.fail(f"not a GLB file (magic {data[:4]!r}, expected b'glTF')")
    return _parse_json(ctx, data), None


def _parse_glb(ctx, data: bytes):
    if len(data) < 12:
        ctx.fail(f"truncated GLB header ({len(data)} of 12 bytes)")
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version == 1:
        ctx.fail("glTF 1.0 binary (KHR_binary_glTF) is not supported; only glTF 2.0")
    if version != 2:
        ctx.fail(f"unknown GLB container version {version}; only glTF 2.0")
    if length > len(data):
        ctx.fail(f"truncated GLB: header says {length} bytes, file has {len(data)}")
    if length < 20:
        ctx.fail(f"GLB length {length} leaves no room for a JSON chunk")
    off, chunks = 12, []
    # the JSON chunk, then the BIN chunk; what follows a BIN chunk is not read
    while off + 8 <= length and not any(t == CHUNK_BIN for t, _ in chunks[1:]):
        clen, ctype = struct.unpack_from("<II", data, off)
        if clen > length - off - 8:
            ctx.fail(f"GLB chunk {len(chunks)} claims {clen} bytes but only {length - off - 8} "
                     "remain in the file")
        chunks.append((ctype, data[off + 8: off + 8 + clen]))
        off += 8 + clen
    if not chunks or chunks[0][0] != CHUNK_JSON:
        ctx.fail("GLB has no JSON chunk first")
    tree = _parse_json(ctx, chunks[0][1])
    bins = [c for t, c in chunks[1:] if t == CHUNK_BIN]
    return tree, (bins[0] if bins else None)


def _parse_json(ctx, raw: bytes) -> dict:
    if raw[:3] == b"\xef\xbb\xbf":
        raw = raw[3:]
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        ctx.fail(f"glTF JSON is not UTF-8 (byte {e.start})")
    try:
        tree = json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as e:
        ctx.fail(f"invalid glTF JSON: {e.msg} at line {e.lineno} column {e.colno}")
    except ValueError as e:
        ctx.fail(f"invalid glTF JSON: {e}")
    except RecursionError:
        ctx.fail("invalid glTF JSON: nested too deeply")
    if not isinstance(tree, dict):
        ctx.fail(f"glTF JSON top level is a {type(tree).__name__}, not an object")
    _check_version(ctx, tree)
    _check_extensions(ctx, tree)
    return tree


def _no_constant(name):
    raise ValueError(f"{name} is not valid JSON")


def _check_version(ctx, tree: dict) -> None:
    asset = tree.get("asset")
    version = asset.get("version") if isinstance(asset, dict) else None
    if version is None:
        looks_v1 = any(isinstance(tree.get(k), dict) for k in ("meshes", "accessors", "nodes"))
        if looks_v1:
            ctx.fail("glTF 1.0 is not supported (objects keyed by id); only glTF 2.0")
        ctx.fail("not a glTF 2.0 file: 'asset.version' missing")
    m = re.fullmatch(r"\s*(\d+)(?:\.(\d+))?\s*", str(version))
    if not m:
        ctx.fail(f"unrecognised glTF version {_short(version)}; only glTF 2.0")
    if m.group(1) != "2":
        ctx.fail(f"glTF {m.group(1)}.{m.group(2) or 0} is not supported; only glTF 2.0")


def _check_extensions(ctx, tree: dict) -> None:
    req = tree.get("extensionsRequired", [])
    if not isinstance(req, list):
        ctx.fail("'extensionsRequired' is not an array")
    missing = sorted({str(e) for e in req} - SUPPORTED_REQUIRED)
    if missing:
        ctx.fail(f"requires glTF extension{'s' if len(missing) > 1 else ''} "
                 f"{', '.join(missing)}, which pixelview does not support")


def load_buffers(doc: Doc) -> None:
    """Read every buffer (GLB chunk, data: URI or a file beside the model). Fatal on failure."""
    ctx = doc.ctx
    for i, b in enumerate(doc.array("buffers")):
        if not isinstance(b, dict):
            ctx.fail(f"buffer {i} is not an object")
        try:
            length = Doc.int_field(b, "byteLength", f"buffer {i}", lo=0)
        except Bad as e:
            ctx.fail(str(e))
        uri = b.get("uri")
        if uri is None:
            if i != 0 or doc.bin_chunk is None:
                ctx.fail(f"buffer {i} has no uri and there is no GLB binary chunk")
            data = doc.bin_chunk
            where = "GLB binary chunk"
        elif not isinstance(uri, str):
            ctx.fail(f"buffer {i} uri is not a string")
        elif is_data_uri(uri):
            try:
                data = decode_data_uri(uri)
            except ResolveError as e:
                ctx.fail(f"buffer {i}: {e}")
            where = "data: URI"
        else:
            try:
                data = ctx.resolver.read(uri, uri=True, max_bytes=length)
            except ResolveError as e:
                ctx.fail(f"buffer {i} {e.describe(uri)}")
            where = f"'{uri}'"
        if len(data) < length:
            ctx.fail(f"buffer {i} ({where}) has {len(data)} bytes, byteLength says {length}")
        doc.buffers.append(data[:length] if len(data) > length else data)
