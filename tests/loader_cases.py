"""Small model files that exercise every branch of the memory-lean readers (issue 14): binary
PLY layouts (the fast path and the ones that fall back), binary STL soups (-0.0 beside 0.0,
NaN facets, degenerate facets, a closed box), OBJ variants (plain v/f, normals, UVs, quads,
negative indices, materials, vertex colours). Written byte by byte here (deterministic), so
``tests/data/loader_digests.json`` holds what the loader before the change made of each."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from loader_util import wavy_grid


def _grid(nx=61, ny=41):
    v, f = wavy_grid(nx, ny)
    return v, f.astype(np.int64)


def _box():
    """A closed, outward-wound cube (12 triangles) with a -0.0 coordinate beside 0.0."""
    v = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)],
                 np.float32)
    v[0] = (-0.0, 0.0, -0.0)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def _sphere():
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=3)
    return np.asarray(s.vertices, np.float32), np.asarray(s.faces, np.int64)


def ply_bytes(vprops, vcols, faces, *, endian="<", count="B", index="i", fmt=None,
              extra_face=None, strips=False) -> bytes:
    """A binary PLY: vertex properties ``vprops`` [(name, struct code)] with columns ``vcols``
    (n x k), faces a list of index sequences (or one strip list when ``strips``)."""
    names = {"f": "float", "d": "double", "B": "uchar", "i": "int", "I": "uint", "h": "short",
             "b": "char", "H": "ushort"}
    n = len(vcols)
    fmt = fmt or ("binary_little_endian" if endian == "<" else "binary_big_endian")
    head = [f"ply", f"format {fmt} 1.0", "comment pixelview test", f"element vertex {n}"]
    head += [f"property {names[c]} {name}" for name, c in vprops]
    el = "tristrips" if strips else "face"
    head.append(f"element {el} {1 if strips else len(faces)}")
    head.append(f"property list {names[count]} {names[index]} vertex_indices")
    for name, c in (extra_face or {}).get("props", []):
        head.append(f"property {names[c]} {name}")
    head.append("end_header")
    out = bytearray(("\n".join(head) + "\n").encode())
    vfmt = endian + "".join(c for _, c in vprops)
    for row in vcols:
        out += struct.pack(vfmt, *[int(x) if c in "BbhHiI" else float(x)
                                   for x, (_, c) in zip(row, vprops)])
    rows = [faces] if strips else faces
    for i, fc in enumerate(rows):
        out += struct.pack(endian + count + index * len(fc), len(fc), *[int(x) for x in fc])
        if extra_face:
            vals = extra_face["values"][i]
            out += struct.pack(endian + "".join(c for _, c in extra_face["props"]),
                               *[int(x) for x in vals])
    return bytes(out)


def stl_bytes(tris: np.ndarray, header: bytes = b"pixelview test stl") -> bytes:
    tris = np.asarray(tris, np.float32).reshape(-1, 3, 3)
    rec = np.zeros(len(tris), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["v"] = tris
    rec["n"] = 0.5          # facet normals are ignored by the loader
    return header.ljust(80, b" ")[:80] + struct.pack("<I", len(tris)) + rec.tobytes()


def obj_text(v, f, *, vn=None, vt=None, colors=None, head="", mtl=None, neg=False) -> str:
    lines = [head] if head else []
    for i, p in enumerate(v):
        s = f"v {p[0]:.6f} {p[1]:.6f} {p[2]:.6f}"
        if colors is not None:
            s += " " + " ".join(f"{c:.4f}" for c in colors[i])
        lines.append(s)
    for p in vt if vt is not None else ():
        lines.append(f"vt {p[0]:.5f} {p[1]:.5f}")
    for p in vn if vn is not None else ():
        lines.append(f"vn {p[0]:.5f} {p[1]:.5f} {p[2]:.5f}")
    nv = len(v)
    for k, fc in enumerate(f):
        if mtl and k % (len(f) // len(mtl) + 1) == 0:
            lines.append(f"usemtl {mtl[k // (len(f) // len(mtl) + 1)]}")
        if neg:
            idx = [str(int(i) - nv) for i in fc]
        elif vn is not None and vt is not None:
            idx = [f"{i + 1}/{i + 1}/{i + 1}" for i in fc]
        elif vn is not None:
            idx = [f"{i + 1}//{i + 1}" for i in fc]
        elif vt is not None:
            idx = [f"{i + 1}/{i + 1}" for i in fc]
        else:
            idx = [str(int(i) + 1) for i in fc]
        lines.append("f " + " ".join(idx))
    return "\n".join(lines) + "\n"


def write_cases(folder: Path) -> list:
    """Writes every case into ``folder``; returns the file names."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    v, f = _grid()
    n = len(v)
    rng = np.random.default_rng(14)
    xyz = [("x", "f"), ("y", "f"), ("z", "f")]
    files = {}
    files["grid.ply"] = ply_bytes(xyz, v, f)
    files["grid_uint.ply"] = ply_bytes(xyz, v, f, count="B", index="I")
    files["grid_ushort_count.ply"] = ply_bytes(xyz, v, f, count="H", index="i")
    files["grid_be_double.ply"] = ply_bytes([("x", "d"), ("y", "d"), ("z", "d")], v, f,
                                            endian=">")
    conf = np.c_[v, rng.random(n)]
    files["grid_extra_prop.ply"] = ply_bytes(xyz + [("confidence", "f")], conf, f)
    nrm = np.c_[v, np.tile([0.0, 0.0, 1.0], (n, 1))]
    nrm[5, 3:] = 0.0                                   # a zero normal: repaired
    files["grid_normals.ply"] = ply_bytes(xyz + [("nx", "f"), ("ny", "f"), ("nz", "f")], nrm, f)
    col = np.c_[v, rng.integers(0, 256, (n, 3))]
    files["grid_colors.ply"] = ply_bytes(xyz + [("red", "B"), ("green", "B"), ("blue", "B")],
                                         col, f)
    uv = np.c_[v, v[:, :2] / 10.0]
    files["grid_uv.ply"] = ply_bytes(xyz + [("s", "f"), ("t", "f")], uv, f)
    quads = np.c_[f[0::2], f[1::2, 2:3]]
    files["grid_quads.ply"] = ply_bytes(xyz, v, quads)
    mixed = [list(q) for q in quads[:200]] + [list(t) for t in f[400:]]
    files["grid_mixed.ply"] = ply_bytes(xyz, v, mixed)
    fcol = rng.integers(0, 256, (len(f), 3))
    files["grid_face_colors.ply"] = ply_bytes(
        xyz, v, f, extra_face={"props": [("red", "B"), ("green", "B"), ("blue", "B")],
                               "values": fcol})
    bad = v.copy()
    bad[3] = np.nan
    bad[7, 2] = np.inf
    bad[11, 0] = 1e20
    fb = f.copy()
    fb[10] = [0, 0, 1]                                  # repeated index
    fb[20] = [1, 2, n + 5]                              # out of range
    fb[21] = [-1, 2, 3]
    files["grid_bad.ply"] = ply_bytes(xyz, bad, fb)
    sv, sf = _sphere()
    files["sphere.ply"] = ply_bytes(xyz, sv, sf)
    bv, bf = _box()
    files["box.ply"] = ply_bytes(xyz, bv, bf)
    files["box_flipped.ply"] = ply_bytes(xyz, bv, bf[:, ::-1])
    strip = [0, 1, 2, 3, 4, -1, 5, 6, 7, 7, 8, -1, 9, 10]
    files["strips.ply"] = ply_bytes(xyz, v[:11], strip, strips=True)
    files["grid_unused.ply"] = ply_bytes(xyz, v, f[: len(f) // 2])

    # STL: triangle soups
    files["grid.stl"] = stl_bytes(v[f])
    soup = bv[bf].copy()
    soup[0, 0] = (0.0, 0.0, 0.0)                        # 0.0 where the other corners have -0.0
    files["box.stl"] = stl_bytes(soup)
    s2 = sv[sf].copy()
    s2[3, 1] = np.nan
    s2[9, 2] = s2[9, 1]                                 # degenerate
    s2[15] = s2[15, 0]                                  # all three corners equal
    files["sphere_bad.stl"] = stl_bytes(s2)
    sharp = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0], [0, 1, 0], [0, 0, 1]],
                      [[0, 0, 0], [0, 0, 1], [1, 0, 0]], [[1, 0, 0], [0, 0, 1], [0, 1, 0]]],
                     np.float32)
    files["tetra.stl"] = stl_bytes(sharp)
    s3 = sv[sf].copy()
    s3[4, 0] = s3[8, 2] = np.nan                        # the same NaN bits in two facets
    s3[12, 1] = s3[13, 0] = 1e20                        # the same far corner twice
    s3[20, 2, 1] = -np.inf
    s3[30] = s3[31]                                     # a duplicate facet
    s3[40, :, 2] = np.where(s3[40, :, 2] == 0, -0.0, s3[40, :, 2])
    files["soup_bad_twice.stl"] = stl_bytes(s3)
    files["solid_header_binary.stl"] = stl_bytes(v[f][:500], header=b"solid but binary")

    # OBJ
    files["grid.obj"] = obj_text(v, f)
    files["grid_head.obj"] = obj_text(v, f, head="# exported\no grid\ng part\ns 1")
    vn = np.tile([0.0, 0.0, 1.0], (n, 1))
    files["grid_vn.obj"] = obj_text(v, f, vn=vn)
    files["grid_vt.obj"] = obj_text(v, f, vt=v[:, :2] / 10.0)
    files["grid_vtvn.obj"] = obj_text(v, f, vt=v[:, :2] / 10.0, vn=vn)
    files["grid_quads.obj"] = obj_text(v, quads)
    files["grid_neg.obj"] = obj_text(v, f, neg=True)
    files["grid_colors.obj"] = obj_text(v, f, colors=rng.random((n, 3)))
    files["grid_mtl.obj"] = obj_text(v, f, head="mtllib grid.mtl", mtl=["red", "blue"])
    files["sphere.obj"] = obj_text(sv, sf)
    bad_obj = obj_text(v, f).replace("v 0.000000 0.000000", "v nan 0.000000", 1)
    files["grid_nan.obj"] = bad_obj
    # OBJ text variants (the fast path and what falls back from it)
    plain = obj_text(v, f)
    files["grid_crlf.obj"] = plain.replace("\n", "\r\n")
    files["grid_cr.obj"] = plain.replace("\n", "\r")
    files["grid_comment_mid.obj"] = plain.replace("\nf ", "  # c\nf ", 3)
    files["grid_tabs.obj"] = plain.replace("v ", "v\t", 5)
    files["grid_spaces.obj"] = plain.replace("f ", "f  ", 7).replace("\nv ", "\n  v ", 4)
    files["grid_trailing.obj"] = plain.replace("\n", " \n", 9)
    files["grid_oname.obj"] = "o first\n" + plain + "o second\nf 1 2 3\n"
    files["grid_gs.obj"] = "# head\ng g1\ns off\n" + plain.replace("\nf ", "\ns 1\nf ", 2)
    files["grid_unused_nan.obj"] = "v nan nan nan\nv 1e20 0 0\n" + obj_text(v, f + 2)[:-1] + "\n"
    files["grid_far.obj"] = plain.replace("v 0.000000 0.000000", "v 1e20 0.000000", 1)
    files["grid_oob.obj"] = plain + f"f 1 2 {n + 3}\n"
    files["grid_zero.obj"] = plain + "f 0 1 2\n"
    files["grid_mixed.obj"] = obj_text(v, f) + "f 1 2 62 61\n"
    files["grid_lines.obj"] = plain + "l 1 2\n"
    files["grid_exp.obj"] = plain.replace("v 0.000000", "v 1.5e-3", 3).replace(
        "v 0.200000", "v +2E+1", 2)
    files["grid_badnum.obj"] = plain.replace("v 0.000000", "v 0x1A", 1)
    files["grid_nan_tok.obj"] = plain.replace("v 0.000000", "v nan", 2).replace(
        "v 0.200000", "v -inf", 1)
    files["grid_bom.obj"] = "\ufeff" + plain
    files["grid_utf8_comment.obj"] = "# caf\u00e9 cr\u00e9\u00e9\n" + plain
    files["grid_v4.obj"] = plain.replace("\n", " 1.0\n", 1)
    files["grid_unused.obj"] = "v 5 5 5\n" + obj_text(v, f + 1)
    uvw = np.c_[v[:, :2] / 10.0, np.zeros(n)]
    files["grid_vt3.obj"] = obj_text(v, f, vt=uvw[:, :2]).replace(
        "\nvt 0.00000 0.00000\n", "\nvt 0.00000 0.00000 0.00000\n")
    files["grid_vt_unused.obj"] = plain + "".join(f"vt {x:.3f} 0.5\n" for x in range(5))
    files["grid_vn_unused.obj"] = plain + "vn 0 0 1\nvn 0 1 0\n"
    files["grid_vn_missing.obj"] = obj_text(v, f, vn=vn).replace("\nvn ", "\n# vn ")
    files["grid_quads_vtvn.obj"] = obj_text(v, quads, vt=v[:, :2] / 10.0, vn=vn)
    split = obj_text(v, f, vt=v[:, :2] / 10.0)
    files["grid_vt_seam.obj"] = split.replace("/1 ", "/2 ", 3)
    files["grid_empty_lines.obj"] = plain.replace("\nf ", "\n\nf ", 5)
    files["grid_noeol.obj"] = plain.rstrip("\n")
    files["grid_points.obj"] = "\n".join(plain.split("\n")[:n]) + "\n"
    for name, body in files.items():
        p = folder / name
        p.write_bytes(body if isinstance(body, bytes) else body.encode())
    (folder / "grid.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    return sorted(files)


def write_mutations(folder: Path, per_file: int = 2, seed: int = 14) -> list:
    """Broken copies of the PLY / STL / OBJ cases (truncated, bytes flipped, inserted or
    deleted, header numbers changed), written into ``folder``: the old and the new loader must
    fail or succeed on each alike, with the same messages. Deterministic (``random.Random``);
    a case added to :func:`write_cases` changes them all, so their digests are then written
    again by the old loader (``tests/loader_digest.py``)."""
    import random
    import re

    folder = Path(folder)
    src = folder / "src"
    names = [n for n in write_cases(src) if n.endswith((".ply", ".stl", ".obj"))]
    rng = random.Random(seed)
    out = []
    for n in names:
        data = (src / n).read_bytes()
        for _ in range(per_file):
            b = bytearray(data)
            op = rng.choice(["trunc", "flip", "insert", "delete", "header", "num"])
            if op == "trunc":
                b = b[:rng.randrange(len(b))]
            elif op == "flip":
                for _ in range(rng.randrange(1, 8)):
                    b[rng.randrange(len(b))] = rng.randrange(256)
            elif op == "insert":
                i = rng.randrange(len(b))
                b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 20)))
            elif op == "delete":
                i = rng.randrange(len(b))
                del b[i:i + rng.randrange(1, 40)]
            elif op == "num":
                found = list(re.finditer(rb"\d+", bytes(b[:600])))
                if found:
                    m = rng.choice(found)
                    b[m.start():m.end()] = str(rng.choice(
                        [0, 1, 2, 3, 4, 255, 256, 65536, 2**31,
                         int(m.group()) + rng.randrange(-3, 4)])).encode()
            else:
                b[rng.randrange(min(len(b), 400))] = rng.choice(b"0123456789 \n-/#vfe")
            name = f"{len(out):03d}_{op}_{n}"
            (folder / name).write_bytes(bytes(b))
            out.append(name)
    return out
