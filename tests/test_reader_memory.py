"""Issue 23 item 6, bounded memory on every mesh reader: the lean ASCII PLY, PLY-with-UVs,
PLY-strips, ASCII STL and OBJ (materials, vertex colours, relative indices) readers give what
the old readers gave, compared live with the frozen old readers (``reader_compare``) on
generated edge cases (``tests/reader_cases.py``) and on broken copies of them (the same
errors, word for word). The shared corpus and the issue-14 cases are compared live the same
way by tests/test_loader_memory.py::test_loads_match_the_old_loader; the peak-memory bound is
there too."""

from __future__ import annotations

import numpy as np
import pytest

import legacy_formats
from reader_cases import write_reader_cases, write_reader_mutations
from reader_compare import compare_file

#: generated cases the lean readers must take (the others must fall back to trimesh's path)
LEAN = {"a_grid", "a_head", "a_crlf", "a_tabs", "a_spaces", "a_sci", "a_double", "a_normals",
        "a_colors_u8", "a_colors_float", "a_face_colors", "a_face_colors_one", "a_quads",
        "a_uv_u", "a_uv_s", "a_uv_texture_u", "a_extra", "a_int_coords", "a_noeol",
        "a_unused", "a_bad_faces", "a_texcoord", "a_texcoord_colors", "a_texcoord_uv",
        "a_texcoord_quads", "a_nan", "a_nan_spelled", "a_face_first",
        # blank lines inside an element: the error trimesh's path raises, raised on the lean path
        "a_blank_line", "a_blank_vertex", "a_blank_first", "a_blank_faces", "a_blank_two",
        "a_blank_spaces_vertex", "a_blank_crlf", "a_blank_colors", "a_blank_face_colors",
        "a_blank_face_first", "b_uv", "b_uv_double", "b_texcoord", "b_texcoord_be",
        "b_uv_half", "s_grid", "s_uint", "s_be_double", "s_short", "s_none", "s_oob",
        "s_colors", "t_grid", "t_upper", "t_crlf_tabs", "t_plain_fmt", "t_bad",
        "t_two_solids", "t_three_solids", "t_one_of_two", "t_empty_first", "t_solid_names",
        "t_empty_solids",
        "o_colors", "o_colors_bytes", "o_colors_mtl", "o_colors_vtvn", "o_mtl",
        "o_mtl_comments", "o_mtl_crlf", "o_mtl_geometry", "o_mtl_interleaved", "o_mtl_missing",
        "o_mtl_nolib", "o_mtl_none_first", "o_mtl_one", "o_mtl_texture", "o_mtl_two_libs",
        "o_mtl_vt", "o_mtl_vtvn", "o_neg", "o_neg_colors", "o_neg_interleaved", "o_neg_mixed",
        "o_neg_mtl", "o_neg_vtvn", "o_sci",
        # issue 23 item 6: tabs, runs of blanks, indentation, comments after a statement, CRLF,
        # names in UTF-8 or a one-byte code page (cleaned up block by block, obj_blocks.py)
        "o_mtl_latin1", "o_mtl_spaces", "o_mtl_tabs", "o_name_latin1", "o_ws_comments",
        "o_ws_crlf_mixed", "o_ws_indent", "o_ws_runs", "o_ws_tabs", "o_ws_utf8",
        "o_ws_vtvn_tabs",
        # MSVC's 1.#IND / 1.#INF / 1.#QNAN and nan / inf spelled out, a UTF-8 BOM
        "o_msvc", "o_msvc_comments", "o_msvc_tabs", "o_nan_spelled", "o_bom", "o_bom_utf8"}


def _lean(path) -> bool:
    from pixelview.scene.readers.obj_plain import read_plain
    from pixelview.scene.readers.ply_binary import read_views
    from pixelview.scene.readers.stl_ascii import read_soup

    data = path.read_bytes()
    if path.suffix == ".obj":
        return read_plain([data]) is not None
    try:
        return (read_views(data) if path.suffix == ".ply" else read_soup(data)) is not None
    except (IndexError, ValueError):
        return True                      # trimesh's error for the file, raised on the lean path


def test_generated_cases_match_the_old_readers(tmp_path):
    names = write_reader_cases(tmp_path)
    differ = {n: d for n in names if (d := compare_file(tmp_path / n))}
    assert differ == {}
    taken = {n.rsplit(".", 1)[0] for n in names if n[-4:] != ".mtl" and _lean(tmp_path / n)}
    assert taken == LEAN                 # each case is on the path it was written for


def test_broken_copies_match_the_old_readers(tmp_path):
    names = write_reader_mutations(tmp_path)
    differ = {n: d for n in names if (d := compare_file(tmp_path / n))}
    assert differ == {}
    assert len(names) >= 150


@pytest.mark.parametrize("seed", range(6))
def test_strips_to_triangles_matches_the_old_one(monkeypatch, seed):
    """Random strips (cuts anywhere, runs shorter than three, repeated indices, uint32
    sentinels), in blocks of 2 positions so the carry between blocks is exercised."""
    from pixelview.scene import normals
    from pixelview.scene.readers.ply_binary import strips_to_triangles

    monkeypatch.setattr(normals, "CHUNK", 2)
    rng = np.random.default_rng(seed)
    idx = rng.integers(-1, 12, 3000)
    idx[rng.random(3000) < 0.1] = -1
    for arr in (idx.astype(np.int32), idx.astype(np.int64), idx.astype(np.int32).view(np.uint32),
                idx[:2], idx[:3], np.full(7, -1)):
        want = legacy_formats.strips_to_triangles(arr)
        got = strips_to_triangles(arr)
        assert np.array_equal(got, want)
        assert got.shape == want.shape and got.dtype.kind == "i"
