"""The render fuzzer's mutation families (:mod:`.fuzz_render`): each ``MUTATORS[family](rnd,
data, ext)`` returns the mutated bytes of a model file and a line saying what was changed, drawn
from ``rnd`` alone (a fixed seed gives the same cases).

- ``byteflip``: 1 to 8 random bytes replaced; ``truncate``: the file cut at a random point;
- ``gltf``: structure-aware edits of the glTF JSON, also inside a GLB (:func:`mutate_gltf`,
  which the animation family calls with its own edit);
- ``text``: OBJ / ASCII PLY / ASCII STL token edits; binary PLY / STL header counts changed.
"""

from __future__ import annotations

import json
import struct

NUMBERS = ("1e20", "-1e20", "3.4e38", "-3.4e38", "1e308", "1e-320", "0", "-0", "nan", "inf",
           "1.#IND", "-1.#INF", "1.#QNAN", "0x1p3", "1e", "--1", "DIGITS", "DIGITS.5")
JSON_VALUES = (0, -1, 1e20, 3.4e38, -3.4e38, 1e308, 2 ** 31, 2 ** 53, 0.5, "x", None, [], {},
               True)


def _byteflip(rnd, data: bytes, ext: str):
    b = bytearray(data)
    k = rnd.randint(1, 8)
    for _ in range(k):
        b[rnd.randrange(len(b))] = rnd.randrange(256)
    return bytes(b), f"{k} bytes replaced"


def _truncate(rnd, data: bytes, ext: str):
    cut = rnd.randrange(1, max(2, len(data)))
    return data[:cut], f"cut at {cut} of {len(data)}"


def _json_leaves(node, path=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _json_leaves(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _json_leaves(v, path + (i,))
    yield path


def _set(doc, path, value):
    node = doc
    for p in path[:-1]:
        node = node[p]
    if path:
        node[path[-1]] = value


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _gltf_edit(rnd, doc) -> str:
    kind = rnd.choice(("number", "number", "delete", "type", "far_node", "count", "instances"))
    if kind == "instances" and doc.get("meshes"):
        n = rnd.choice((200, 2000, 20000))
        doc["nodes"] = doc.get("nodes", []) + [
            {"mesh": 0, "translation": [i % 150 * 2.0, i // 150 * 2.0, 0.0]} for i in range(n)]
        doc["scenes"] = [{"nodes": list(range(len(doc["nodes"]) - n, len(doc["nodes"])))}]
        doc["scene"] = 0
        return f"mesh 0 on {n} nodes"
    if kind == "far_node" and doc.get("nodes"):
        i = rnd.randrange(len(doc["nodes"]))
        node = doc["nodes"][i]
        node.pop("matrix", None)
        v = rnd.choice((1e20, 3.4e38, 1e12, -1e15))
        node["translation"] = [v, 0.0, 0.0]
        return f"node {i} translation {v:g}"
    if kind == "count" and doc.get("accessors"):
        i = rnd.randrange(len(doc["accessors"]))
        v = rnd.choice((0, 2 ** 31, 2 ** 28 + 1, 10 ** 9))
        doc["accessors"][i]["count"] = v
        return f"accessor {i} count {v}"
    leaves = [p for p in _json_leaves(doc) if p and p[0] not in ("buffers",)]
    path = rnd.choice(leaves)
    if kind == "delete":
        parent = _get(doc, path[:-1])
        if isinstance(parent, dict):
            del parent[path[-1]]
            return f"deleted {'/'.join(map(str, path))}"
    value = rnd.choice(JSON_VALUES) if kind == "type" else rnd.choice(JSON_VALUES[:8])
    _set(doc, path, value)
    return f"{'/'.join(map(str, path))} = {json.dumps(value)}"


def mutate_gltf(rnd, data: bytes, ext: str, edit=None):
    try:
        if ext == ".glb":
            jlen = struct.unpack_from("<I", data, 12)[0]
            doc = json.loads(data[20:20 + jlen])
            rest = data[20 + jlen:]
        else:
            doc, rest = json.loads(data), None
    except (ValueError, struct.error, UnicodeDecodeError):
        return _byteflip(rnd, data, ext)
    edits = [(edit or _gltf_edit)(rnd, doc) for _ in range(rnd.randint(1, 3))]
    text = json.dumps(doc).encode()
    if rest is None:
        return text, "; ".join(edits)
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body, "; ".join(edits)


def _spelling(rnd) -> str:
    s = rnd.choice(NUMBERS)
    return s.replace("DIGITS", "1" * rnd.choice((1000, 100000)))


def _text(rnd, data: bytes, ext: str):
    head = data[:512]
    binary = ext in (".ply", ".stl") and (b"binary" in head or not head.startswith(b"solid")
                                          and ext == ".stl")
    if binary:
        return _binary_header(rnd, data, ext)
    lines = data.split(b"\n")
    edits = []
    for _ in range(rnd.randint(1, 4)):
        i = rnd.randrange(len(lines))
        kind = rnd.choice(("number", "number", "number", "drop", "repeat", "face", "garbage"))
        toks = lines[i].split(b" ")
        nums = [j for j, t in enumerate(toks) if t[:1].isdigit() or t[:1] in b"-."]
        if kind == "number" and nums:
            j = rnd.choice(nums)
            sp = _spelling(rnd)
            toks[j] = sp.encode()
            lines[i] = b" ".join(toks)
            edits.append(f"line {i + 1} token {j} -> {sp[:12]}")
        elif kind == "drop":
            del lines[i]
            edits.append(f"line {i + 1} dropped")
        elif kind == "repeat":
            n = rnd.choice((2, 1000)) if len(lines[i]) < 200 else 2
            lines[i:i + 1] = [lines[i]] * n
            edits.append(f"line {i + 1} x{n}")
        elif kind == "face" and ext == ".obj":
            idx = " ".join(str(rnd.choice((0, -1, -99999, 1, 2, 3, 10 ** 12)))
                           for _ in range(rnd.randint(1, 5)))
            lines.insert(i, f"f {idx}".encode())
            edits.append(f"face 'f {idx}' at line {i + 1}")
        else:
            junk = bytes(rnd.randrange(32, 127) for _ in range(rnd.randint(1, 40)))
            lines.insert(i, junk)
            edits.append(f"garbage at line {i + 1}")
    return b"\n".join(lines), "; ".join(edits) or "unchanged"


def _binary_header(rnd, data: bytes, ext: str):
    v = rnd.choice((0, 1, 2 ** 31 - 1, 2 ** 32 - 1, 10 ** 7))
    if ext == ".stl":
        return data[:80] + struct.pack("<I", v & 0xFFFFFFFF) + data[84:], f"triangle count {v}"
    head, sep, body = data.partition(b"end_header")
    lines = head.split(b"\n")
    el = [i for i, ln in enumerate(lines) if ln.startswith(b"element")]
    if not el:
        return _byteflip(rnd, data, ext)
    i = rnd.choice(el)
    parts = lines[i].split(b" ")
    parts[-1] = str(v).encode()
    lines[i] = b" ".join(parts)
    return b"\n".join(lines) + sep + body, f"header '{lines[i].decode(errors='replace')}'"


MUTATORS = {"byteflip": _byteflip, "truncate": _truncate, "gltf": mutate_gltf,
            "text": _text}
