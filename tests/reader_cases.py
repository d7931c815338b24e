"""Small files for the lean readers of issue 23 item 6: ASCII PLY, binary PLY with UVs or
triangle strips, ASCII STL and OBJ with materials, vertex colours or negative indices, each
written alike in the ways files in the wild differ (comments, blank lines, ``\\r\\n``, tabs,
scientific notation, non-UTF-8 names, ...), plus cases that must fall back to the old path,
and broken copies of all of them. Compared live with the frozen old readers
(tests/test_reader_memory.py)."""

from __future__ import annotations

import random
import re
from pathlib import Path

import numpy as np

from loader_cases import obj_text, ply_bytes
from loader_util import wavy_grid

XYZ = [("x", "f"), ("y", "f"), ("z", "f")]
_TYPES = {"f": "float", "d": "double", "B": "uchar", "i": "int", "I": "uint"}


def ply_ascii(props, cols, faces, *, fmt=("%.6f",), face_props=(), face_vals=None,
              head=(), index="vertex_indices", count="uchar", eol="\n", sep=" ",
              tail="") -> bytes:
    """An ASCII PLY: vertex properties ``props`` [(name, code)], rows ``cols``, faces a list
    of index sequences (``face_props`` / ``face_vals``: scalar properties after the list)."""
    lines = ["ply", "format ascii 1.0", *head, f"element vertex {len(cols)}"]
    lines += [f"property {_TYPES[c]} {n}" for n, c in props]
    lines += [f"element face {len(faces)}", f"property list {count} int {index}"]
    lines += [f"property {_TYPES[c]} {n}" for n, c in face_props]
    lines.append("end_header")
    for row in cols:
        lines.append(sep.join(str(int(x)) if c in "BiI" else (fmt[i % len(fmt)] % x)
                              for i, (x, (_, c)) in enumerate(zip(row, props))))
    for i, fc in enumerate(faces):
        extra = [str(int(x)) for x in face_vals[i]] if face_vals is not None else []
        lines.append(sep.join([str(len(fc))] + [str(int(x)) for x in fc] + extra))
    return (eol.join(lines) + eol + tail).encode()


def stl_ascii(tris, *, name="part", fmt="%.6e", upper=False, eol="\n", indent="  ") -> bytes:
    out = [f"solid {name}"]
    for t in np.asarray(tris, np.float64).reshape(-1, 3, 3):
        out += [f"{indent}facet normal 0 0 1", f"{indent * 2}outer loop"]
        out += [f"{indent * 3}vertex " + " ".join(fmt % x for x in p) for p in t]
        out += [f"{indent * 2}endloop", f"{indent}endfacet"]
    out.append(f"endsolid {name}")
    text = eol.join(out) + eol
    return (text.upper() if upper else text).encode()


def _cases() -> dict:
    v, f = wavy_grid(31, 21)
    v, f = v.astype(np.float64), f.astype(np.int64)
    n, m = len(v), len(f)
    rng = np.random.default_rng(23)
    quads = np.c_[f[0::2], f[1::2, 2:3]]
    files = {}
    # ASCII PLY: the lean path
    files["a_grid.ply"] = ply_ascii(XYZ, v, f)
    files["a_head.ply"] = ply_ascii(XYZ, v, f, head=("comment made by a test",
                                                       "obj_info generated",
                                                       "comment TextureFile missing.png"))
    files["a_crlf.ply"] = ply_ascii(XYZ, v, f, eol="\r\n")
    files["a_tabs.ply"] = ply_ascii(XYZ, v, f, sep="\t")
    files["a_spaces.ply"] = ply_ascii(XYZ, v, f, sep="   ").replace(b"\n", b"  \n")
    files["a_sci.ply"] = ply_ascii(XYZ, v * 1e-3, f, fmt=("%.8e", "%+.3E", "%g"))
    files["a_double.ply"] = ply_ascii([("x", "d"), ("y", "d"), ("z", "d")], v / 3, f,
                                      fmt=("%.17g",))
    nrm = np.c_[v, rng.normal(size=(n, 3))]
    files["a_normals.ply"] = ply_ascii(XYZ + [("nx", "f"), ("ny", "f"), ("nz", "f")], nrm, f)
    rgba = np.c_[v, rng.integers(0, 256, (n, 4))]
    files["a_colors_u8.ply"] = ply_ascii(
        XYZ + [("red", "B"), ("green", "B"), ("blue", "B"), ("alpha", "B")], rgba, f)
    rgbf = np.c_[v, rng.random((n, 3))]
    files["a_colors_float.ply"] = ply_ascii(
        XYZ + [("red", "f"), ("green", "f"), ("blue", "f")], rgbf, f)
    files["a_face_colors.ply"] = ply_ascii(
        XYZ, v, f, face_props=[("red", "B"), ("green", "B"), ("blue", "B")],
        face_vals=rng.integers(0, 256, (m, 3)))
    files["a_face_colors_one.ply"] = ply_ascii(
        XYZ, v, f, face_props=[("red", "B"), ("green", "B"), ("blue", "B")],
        face_vals=np.tile([200, 10, 30], (m, 1)))
    files["a_quads.ply"] = ply_ascii(XYZ, v, quads, index="vertex_index", count="int")
    for a, b in (("u", "v"), ("s", "t"), ("texture_u", "texture_v")):
        files[f"a_uv_{a}.ply"] = ply_ascii(XYZ + [(a, "f"), (b, "f")], np.c_[v, v[:, :2] / 9], f)
    files["a_extra.ply"] = ply_ascii(XYZ + [("confidence", "f"), ("intensity", "f")],
                                     np.c_[v, rng.random((n, 2))], f)
    files["a_int_coords.ply"] = ply_ascii([("x", "i"), ("y", "i"), ("z", "i")],
                                          np.round(v * 10), f)
    files["a_tail.ply"] = ply_ascii(XYZ, v, f, tail="junk after the faces\n\n")
    files["a_noeol.ply"] = ply_ascii(XYZ, v, f).rstrip(b"\n")
    files["a_unused.ply"] = ply_ascii(XYZ, v, f[: m // 3])
    bad = v.copy()
    bad[4] = 1e20
    fb = f.copy()
    fb[3] = [0, 0, 1]
    fb[7] = [1, 2, n + 4]
    files["a_bad_faces.ply"] = ply_ascii(XYZ, bad, fb)
    # ASCII PLY: what falls back to trimesh's path
    plain = ply_ascii(XYZ, v, f)
    files["a_blank_line.ply"] = plain.replace(b"\n3 ", b"\n\n3 ", 1)
    # blank lines inside an element (issue 23 item 6): trimesh's path fails on them; the
    # lean reader raises its error (a face row without a count: IndexError; vertex rows of
    # different lengths: ValueError) or falls back where the outcome depends on more
    body = plain.index(b"end_header\n") + 11

    def line_at(data, k, text):           # ``text`` as data line ``k`` (0: the first)
        at = data.index(b"end_header\n") + 11
        for _ in range(k):
            at = data.index(b"\n", at) + 1
        return data[:at] + text + data[at:]

    files["a_blank_vertex.ply"] = line_at(plain, n // 2, b"\n")
    files["a_blank_first.ply"] = line_at(plain, 0, b"\n")
    files["a_blank_faces.ply"] = line_at(plain, n + m // 2, b"\n")
    files["a_blank_two.ply"] = line_at(line_at(plain, n + 5, b"\n"), 3, b"\n")
    files["a_blank_spaces_vertex.ply"] = line_at(plain, 7, b"  \t\n")
    files["a_blank_spaces_face.ply"] = line_at(plain, n + 4, b"  \n")      # the value -1
    crlf = ply_ascii(XYZ, v, f, eol="\r\n")
    files["a_blank_crlf.ply"] = crlf.replace(b"\r\n3 ", b"\r\n\r\n3 ", 3).replace(
        b"\r\n\r\n3 ", b"\r\n3 ", 2)
    files["a_blank_colors.ply"] = line_at(files["a_colors_u8.ply"], 9, b"\n")
    files["a_blank_face_colors.ply"] = line_at(files["a_face_colors.ply"], n + 2, b"\n")
    swapped = plain[:body].replace(b"element vertex", b"element xvertex")
    swapped = re.sub(rb"(element xvertex \d+\n(?:property [^\n]*\n)+)"
                     rb"(element face \d+\n(?:property [^\n]*\n)+)", rb"\2\1", swapped)
    rows = plain[body:].split(b"\n")
    swapped = swapped.replace(b"xvertex", b"vertex") + b"\n".join(rows[n:-1] + rows[:n]) + b"\n"
    files["a_face_first.ply"] = swapped
    files["a_blank_face_first.ply"] = (swapped[:swapped.index(b"end_header\n") + 11]
                                       + b"\n".join(rows[n:-1] + rows[:5] + [b""] + rows[5:n])
                                       + b"\n")
    last = rows[n - 1]                    # the vertex line a blank one shifts into the faces
    files["a_blank_nan_spill.ply"] = line_at(
        plain.replace(b"\n" + last + b"\n", b"\nnan " + last.split(b" ", 1)[1] + b"\n"), 3,
        b"\n")
    files["a_blank_uv.ply"] = line_at(files["a_uv_u.ply"], 5, b"\n")
    files["a_nan.ply"] = plain.replace(b"\n0.000000 ", b"\nnan ", 2)
    files["a_nan_spelled.ply"] = plain.replace(b"\n0.000000 ", b"\nNaN ", 1).replace(
        b"\n1.000000 ", b"\n-inf ", 1).replace(b" 0.000000\n", b" Infinity\n", 1)
    files["a_nan_index.ply"] = plain.replace(b"\n3 0 ", b"\n3 nan ", 1)
    files["a_nan_word.ply"] = plain.replace(b"\n0.000000 ", b"\nnana ", 1)
    files["a_mixed.ply"] = ply_ascii(XYZ, v, [list(q) for q in quads[:50]] + [list(t) for t in f])
    files["a_short.ply"] = plain[: plain.rindex(b"\n3 ")]
    files["a_cr.ply"] = plain.replace(b"\n", b"\r")
    files["a_comment_data.ply"] = plain.replace(b"\n3 ", b"\ncomment here\n3 ", 1)
    files["a_uv_oob.ply"] = ply_ascii(XYZ + [("u", "f"), ("v", "f")], np.c_[v, v[:, :2]], fb)
    files["a_latin1.ply"] = plain.replace(b"format ascii 1.0\n",
                                          b"format ascii 1.0\ncomment caf\xe9\n")
    files["a_points.ply"] = plain.replace(f"element face {m}".encode(), b"element face 0")
    # binary PLY with UVs
    files["b_uv.ply"] = ply_bytes(XYZ + [("u", "f"), ("v", "f")], np.c_[v, v[:, :2] / 7], f)
    files["b_uv_double.ply"] = ply_bytes(XYZ + [("texture_u", "d"), ("texture_v", "d")],
                                         np.c_[v, v[:, :2] / 7], quads)
    tc = rng.random((m, 6)).astype(np.float32)          # corners of one vertex disagree
    files["b_texcoord.ply"] = _with_texcoord(v, f, tc)
    files["b_texcoord_be.ply"] = _with_texcoord(v, f, tc, endian=">")
    files["b_uv_oob.ply"] = ply_bytes(XYZ + [("s", "f"), ("t", "f")], np.c_[v, v[:, :2]], fb)
    files["b_uv_half.ply"] = ply_bytes(XYZ + [("u", "f")], np.c_[v, v[:, 0]], f)
    files["b_texcoord_odd.ply"] = _with_texcoord(v, f, tc[:, :4])
    files["a_texcoord.ply"] = _ascii_texcoord(v, f, tc)
    files["a_blank_texcoord.ply"] = files["a_texcoord.ply"].replace(b"\n3 ", b"\n\n3 ", 1)
    files["a_texcoord_colors.ply"] = _ascii_texcoord(v, f, tc, colors=rng.integers(0, 256, (m, 3)))
    files["a_texcoord_uv.ply"] = _ascii_texcoord(v, f, tc, uv=True)
    qt = rng.random((len(quads), 8)).astype(np.float32)
    files["a_texcoord_quads.ply"] = _ascii_texcoord(v, quads, qt)
    files["a_texcoord_one.ply"] = _ascii_texcoord(v, f[:1], tc[:1])
    files["a_texcoord_odd.ply"] = _ascii_texcoord(v, f, tc[:, :4])
    files["a_texcoord_oob.ply"] = _ascii_texcoord(v, fb, tc)
    ragged = _ascii_texcoord(v, f, tc).decode().split("\n")
    at = ragged.index("end_header") + n + 2                      # a face row: 3 + 6 -> 4 + 5
    r = ragged[at].split()
    ragged[at] = " ".join(["4", *r[1:4], r[5], "5", *r[6:]])
    files["a_texcoord_ragged.ply"] = "\n".join(ragged).encode()
    # binary PLY with triangle strips
    strip = _strips(31, 21)
    files["s_grid.ply"] = ply_bytes(XYZ, v, strip, strips=True, count="i")
    files["s_uint.ply"] = ply_bytes(XYZ, v, [i if i >= 0 else 2**32 - 1 for i in strip],
                                    strips=True, index="I", count="i")
    files["s_be_double.ply"] = ply_bytes([("x", "d"), ("y", "d"), ("z", "d")], v, strip,
                                         strips=True, endian=">", count="i")
    files["s_short.ply"] = ply_bytes(XYZ, v[:12], [0, 1, -1, 2, 3, 4, -1, -1, 5, 6, 6, 7, 8,
                                                   -1, 9, 10, 11, 9], strips=True)
    files["s_none.ply"] = ply_bytes(XYZ, v[:5], [0, 1, -1, 2, 3], strips=True)
    files["s_oob.ply"] = ply_bytes(XYZ, v[:8], [0, 1, 2, 3, 40, 5, -7, 6, 7], strips=True)
    files["s_colors.ply"] = ply_bytes(XYZ + [("red", "B"), ("green", "B"), ("blue", "B")],
                                      np.c_[v, rng.integers(0, 256, (n, 3))], strip, strips=True,
                                      count="i")
    # ASCII STL
    soup = v[f]
    files["t_grid.stl"] = stl_ascii(soup)
    files["t_upper.stl"] = stl_ascii(soup, upper=True)
    files["t_crlf_tabs.stl"] = stl_ascii(soup, eol="\r\n", indent="\t")
    files["t_plain_fmt.stl"] = stl_ascii(soup * 1e3, fmt="%.4f", name="")
    sb = soup.copy()
    sb[2, 1] = np.nan
    sb[5, 0, 2] = -0.0
    sb[6] = sb[6, 0]
    sb[9, 2] = 1e20
    files["t_bad.stl"] = stl_ascii(sb, fmt="%.17g")
    files["t_vertex_name.stl"] = stl_ascii(soup, name="vertex_model")
    files["t_two_solids.stl"] = stl_ascii(soup[:20]) + stl_ascii(soup[20:], name="b")
    files["t_three_solids.stl"] = (stl_ascii(soup[:9], name="a") + stl_ascii(soup[9:30])
                                   + stl_ascii(soup[30:], name="c"))
    files["t_one_of_two.stl"] = stl_ascii(soup) + stl_ascii([], name="empty")
    files["t_empty_first.stl"] = stl_ascii([], name="") + stl_ascii(soup, upper=True)
    files["t_solid_names.stl"] = stl_ascii(soup[:20], name="mysolid") + stl_ascii(soup[20:])
    files["t_empty_solids.stl"] = stl_ascii([]) + stl_ascii([], name="b")
    files["t_end_first.stl"] = b"endsolid x\n" + stl_ascii(soup)
    files["t_second_bad.stl"] = stl_ascii(soup[:20]) + stl_ascii(soup[20:]).replace(
        b"vertex", b"vertex 1", 1)
    files["t_no_end.stl"] = stl_ascii(soup).replace(b"endsolid part\n", b"")
    files["t_count.stl"] = stl_ascii(soup).replace(b"vertex", b"vertex 1", 1)
    files["t_garbage.stl"] = stl_ascii(soup).replace(b"vertex 0.0", b"vertex zz", 1)
    files["t_latin1.stl"] = stl_ascii(soup, name="caf\xe9".encode("latin-1").decode("latin-1"))
    files["t_latin1.stl"] = files["t_latin1.stl"].replace(b"caf\xc3\xa9", b"caf\xe9")
    files.update(_obj_cases(v, f, quads, rng))
    return files


def _obj_cases(v, f, quads, rng) -> dict:
    n, m = len(v), len(f)
    vt, vn = v[:, :2] / 10.0, np.tile([0.0, 0.0, 1.0], (n, 1))
    files = {}
    mats = ["red", "blue", "mat mat 2"]
    head = "mtllib lib.mtl"
    files["o_mtl.obj"] = obj_text(v, f, head=head, mtl=mats)
    files["o_mtl_vtvn.obj"] = obj_text(v, f, head=head, mtl=mats, vt=vt, vn=vn)
    files["o_mtl_vt.obj"] = obj_text(v, quads, head="o sheet\n" + head, mtl=mats[:2], vt=vt)
    files["o_mtl_one.obj"] = obj_text(v, f, head=head, mtl=["red"])
    body = obj_text(v, f, head=head, mtl=mats)
    first = body.index("usemtl")
    faces_before = "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f[-40:])
    files["o_mtl_none_first.obj"] = body[:first] + faces_before + body[first:]
    files["o_mtl_interleaved.obj"] = body + "usemtl red\n" + faces_before + "usemtl nodef\n"
    files["o_mtl_geometry.obj"] = obj_text(v, f, head="mtllib lib.mtl\no geometry", mtl=[
        "geometry", "blue"])
    files["o_mtl_missing.obj"] = obj_text(v, f, head="mtllib missing.mtl", mtl=mats)
    files["o_mtl_two_libs.obj"] = obj_text(v, f, head="mtllib lib.mtl missing.mtl", mtl=mats)
    files["o_mtl_nolib.obj"] = obj_text(v, f, mtl=mats)
    files["o_mtl_texture.obj"] = obj_text(v, f, head="mtllib tex.mtl", mtl=["tex"], vt=vt)
    files["o_mtl_crlf.obj"] = body.replace("\n", "\r\n")
    files["o_mtl_comments.obj"] = "# a comment\n\n" + body.replace("\nusemtl",
                                                                  "\n# next\n\nusemtl")
    files["o_mtl_tabs.obj"] = body.replace("usemtl ", "usemtl\t", 1)
    files["o_mtl_spaces.obj"] = body.replace("\nf ", "\nf  ", 3)
    files["o_mtl_latin1.obj"] = body.replace("usemtl red", "usemtl caf\xe9")
    files["o_name_latin1.obj"] = "o caf\xe9\n" + obj_text(v, f)
    files["o_sci.obj"] = obj_text(v * 1e-4, f, head=head, mtl=mats).replace(
        "v 0.000000", "v 1.5e-3", 3)
    cols = rng.random((n, 3))
    files["o_colors.obj"] = obj_text(v, f, colors=cols)
    files["o_colors_bytes.obj"] = obj_text(v, f, colors=np.floor(cols * 255))
    files["o_colors_vtvn.obj"] = obj_text(v, f, colors=cols, vt=vt, vn=vn)
    files["o_colors_mtl.obj"] = obj_text(v, f, colors=cols, head=head, mtl=mats)
    some = obj_text(v, f, colors=cols).split("\n")
    some[5] = " ".join(some[5].split()[:4])         # one vertex without a colour
    files["o_colors_some.obj"] = "\n".join(some)
    files["o_neg.obj"] = obj_text(v, f, neg=True)
    files["o_neg_mtl.obj"] = obj_text(v, f, neg=True, head=head, mtl=mats)
    files["o_neg_colors.obj"] = obj_text(v, f, neg=True, colors=cols)
    mixed = obj_text(v, f).split("\n")
    for i, ln in enumerate(mixed):
        if ln.startswith("f ") and i % 3 == 0:
            a = ln.split()
            mixed[i] = f"f {a[1]} {int(a[2]) - n - 1} {a[3]}"
    files["o_neg_mixed.obj"] = "\n".join(mixed)
    files["o_neg_interleaved.obj"] = _interleaved(v, quads)
    files["o_neg_vtvn.obj"] = _interleaved(v, quads, attrs=True)
    files["o_neg_forward.obj"] = (_interleaved(v, quads[:10]) + "f 1 2 50\n"
                                  + _interleaved(v, quads[10:20]))
    files["o_neg_forward_pos.obj"] = "f 1 2 3\n" + _interleaved(v, quads)
    files["o_neg_zero.obj"] = obj_text(v, f, neg=True).replace(f"f {-n}", "f -0", 1)
    files["o_neg_far.obj"] = obj_text(v, f, neg=True) + f"f -1 -2 {-n - 5}\n"
    files.update(_obj_layouts(v, f, vt, vn, body))
    return files


def _obj_layouts(v, f, vt, vn, body) -> dict:
    """Issue 23 item 6: layouts the block parser cleans up as the old path does."""
    files = {"o_ws_tabs.obj": body.replace(" ", "\t"),
             "o_ws_runs.obj": body.replace(" ", "   "),
             "o_ws_indent.obj": "".join(f"  {ln} \t\n" for ln in body.split("\n")),
             "o_ws_vtvn_tabs.obj": obj_text(v, f, vt=vt, vn=vn).replace(" ", " \t ")}
    lines = body.split("\n")
    for i in range(0, len(lines), 4):
        lines[i] += " # note " + str(i)
    files["o_ws_comments.obj"] = "\n".join(lines).replace("mtllib lib.mtl",
                                                          "mtllib lib.mtl # the library")
    files["o_ws_crlf_mixed.obj"] = files["o_ws_comments.obj"].replace(" ", "\t ").replace(
        "\n", "\r\n")
    utf8 = "o pi\xe8ce\n" + body.replace("usemtl red", "usemtl caf\xe9 # r\xf6t")
    files["o_ws_utf8.obj"] = utf8.encode("utf-8")
    files["o_ws_cp1252.obj"] = body.replace("usemtl red", "usemtl caf\xe9\t\u20ac").encode(
        "cp1252")
    files["o_ws_nbsp.obj"] = body.replace("usemtl red", "usemtl caf\xa0e")
    # MSVC's NaN / Inf spellings and nan / inf spelled out, a UTF-8 BOM (issue 23 item 6)
    lines = body.split("\n")
    vs = [i for i, ln in enumerate(lines) if ln.startswith("v ")]
    for k, tok in zip(vs[3::7], ["1.#QNAN", "-1.#IND", "1.#INF", "-1.#INF00", "1.#SNAN",
                                  "+1.#IND0", "1.#qnan", "0.#NAN"] * 20):
        a = lines[k].split()
        lines[k] = " ".join(a[:2] + [tok] + a[3:])
    msvc = "\n".join(lines)
    files["o_msvc.obj"] = msvc
    files["o_msvc_comments.obj"] = ("# exported 1.#INF # 1.#IND\no part #IND\n"
                                    + msvc.replace("usemtl blue", "usemtl blue # -1.#INF"))
    files["o_msvc_tabs.obj"] = msvc.replace(" ", "\t")
    files["o_msvc_latin1.obj"] = "o caf\xe9\n" + msvc
    spelled = body.replace("\nv 0.000000 ", "\nv nan ", 3).replace(
        "\nv 1.000000 ", "\nv -inf ", 2).replace(" 0.000000\n", " Infinity\n", 2).replace(
        "\nv 2.000000 ", "\nv +NaN ", 1)
    files["o_nan_spelled.obj"] = spelled
    files["o_nan_word.obj"] = body.replace("\nv 0.000000 ", "\nv nana ", 1)
    files["o_bom.obj"] = b"\xef\xbb\xbf" + body.encode("ascii")
    files["o_bom_utf8.obj"] = b"\xef\xbb\xbf" + utf8.encode("utf-8")
    files["o_bom_latin1.obj"] = b"\xef\xbb\xbf" + body.replace("usemtl red",
                                                               "usemtl caf\xe9").encode("latin-1")
    files["o_utf16.obj"] = body.encode("utf-16")
    return files


def _interleaved(v, quads, attrs=False) -> str:
    """Each quad's four corners as v lines, then the quad by relative indices."""
    out = []
    for q in quads:
        for i in q:
            out.append("v %.6f %.6f %.6f" % tuple(v[i]))
            if attrs:
                out += ["vt %.5f %.5f" % tuple(v[i, :2] / 10), "vn 0 0 1"]
        refs = ["-4", "-3", "-2", "-1"]
        out.append("f " + " ".join(f"{r}/{r}/{r}" if attrs else r for r in refs))
    return "\n".join(out) + "\n"


def _ascii_texcoord(v, f, tc, colors=None, uv=False) -> bytes:
    """An ASCII PLY whose faces hold a ``texcoord`` list after the index list (``colors``:
    red green blue bytes after it; ``uv``: vertex u v too, which the list overrides)."""
    props = XYZ + ([("u", "f"), ("v", "f")] if uv else [])
    text = ply_ascii(props, np.c_[v, v[:, :2] / 9] if uv else v, []).decode()
    head, _, body = text.partition("end_header\n")
    head = head.replace("element face 0", f"element face {len(f)}")
    head += "property list uchar float texcoord\n"
    if colors is not None:
        head += "".join(f"property uchar {c}\n" for c in ("red", "green", "blue"))
    rows = []
    for i, fc in enumerate(f):
        row = [str(len(fc)), *map(str, fc), str(tc.shape[1]), *("%.6f" % x for x in tc[i])]
        row += [str(int(c)) for c in colors[i]] if colors is not None else []
        rows.append(" ".join(row))
    return (head + "end_header\n" + body + "\n".join(rows) + "\n").encode()


def _with_texcoord(v, f, tc, endian="<") -> bytes:
    head = (f"ply\nformat {'binary_little_endian' if endian == '<' else 'binary_big_endian'} "
            f"1.0\nelement vertex {len(v)}\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {len(f)}\nproperty list uchar int vertex_indices\n"
            "property list uchar float texcoord\nend_header\n")
    k = tc.shape[1]
    rec = np.empty(len(f), dtype=[("n", "u1"), ("i", endian + "i4", 3), ("c", "u1"),
                                  ("t", endian + "f4", k)])
    rec["n"], rec["i"], rec["c"], rec["t"] = 3, f, k, tc
    return head.encode() + v.astype(endian + "f4").tobytes() + rec.tobytes()


def _strips(nx: int, ny: int) -> list:
    """One strip per row of an nx x ny grid (wavy_grid's numbering), -1 between rows."""
    out = []
    for r in range(ny - 1):
        for c in range(nx):
            out += [r * nx + c, (r + 1) * nx + c]
        out.append(-1)
    return out[:-1]


def write_reader_cases(folder: Path) -> list:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = _cases()
    for name, body in files.items():
        (folder / name).write_bytes(body if isinstance(body, bytes) else body.encode("latin-1"))
    (folder / "lib.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\nd 0.5\n"
                                    "newmtl mat mat 2\nKd 0.2 0.7 0.1\nnewmtl geometry\n"
                                    "Kd 0.5 0.5 0.5\n")
    (folder / "tex.mtl").write_text("newmtl tex\nKd 1 1 1\nmap_Kd -s 1 1 1 missing.png\n")
    return sorted(files)


def write_reader_mutations(folder: Path, per_file: int = 3, seed: int = 23) -> list:
    """Broken copies of the cases (truncated, bytes flipped / inserted / deleted, numbers
    changed): the old and the new readers must fail or succeed alike, with the same words."""
    folder = Path(folder)
    files = _cases()
    rng = random.Random(seed)
    out = []
    write_reader_cases(folder)            # the .mtl files beside the broken copies
    for n, data in sorted(files.items()):
        data = data if isinstance(data, bytes) else data.encode("latin-1")
        for _ in range(per_file):
            b = bytearray(data)
            op = rng.choice(["trunc", "flip", "insert", "delete", "num"])
            if op == "trunc":
                b = b[:rng.randrange(1, len(b))]
            elif op == "flip":
                for _ in range(rng.randrange(1, 6)):
                    b[rng.randrange(len(b))] = rng.choice(b"0123456789 \n\r\t-.e/#vfnx\xe9\0")
            elif op == "insert":
                i = rng.randrange(len(b))
                b[i:i] = rng.choice([b"\n", b" ", b"-", b"1e", b"nan", b"\n\n", b"3 1 2 3\n"])
            elif op == "delete":
                i = rng.randrange(len(b))
                del b[i:i + rng.randrange(1, 30)]
            else:
                found = list(re.finditer(rb"\d+", bytes(b)))
                if found:
                    mt = rng.choice(found)
                    b[mt.start():mt.end()] = str(rng.choice(
                        [0, 1, 2, 3, 255, 2**31, int(mt.group()) + rng.randrange(-3, 4)])).encode()
            name = f"m{len(out):03d}_{op}_{n}"
            (folder / name).write_bytes(bytes(b))
            out.append(name)
    return out
