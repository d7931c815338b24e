"""Broken and extreme inputs, each generated in a temporary folder: only LoadError comes out,
with a one-line message naming the file and the cause; what can be repaired is, with a warning."""

from __future__ import annotations

import json
import struct
import time

import numpy as np
import pytest

from pixelview.errors import LoadError
from pixelview.scene.readers.load import load_scene

from loader_util import GltfBuilder, cube, png_bytes, png_claiming, read_glb, wavy_grid, write_glb

EXTS = (".glb", ".gltf", ".obj", ".ply", ".stl")


def load_error(path, *fragments) -> str:
    with pytest.raises(LoadError) as ei:
        load_scene(path)
    msg = str(ei.value)
    assert "\n" not in msg and msg.startswith(path.name + ": "), msg
    for f in fragments:
        assert f in msg, msg
    return msg


def warned(scene, *fragments):
    for w in scene.warnings:
        assert "\n" not in w
    hits = [w for w in scene.warnings if all(f in w for f in fragments)]
    assert hits, scene.warnings
    return hits[0]


def cube_glb(tmp_path, name="c.glb", **mesh_kw):
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f, **mesh_kw))
    return b.write_glb(tmp_path / name)


# -- files that are not models ---------------------------------------------------------------

@pytest.mark.parametrize("ext", EXTS)
def test_empty_file(tmp_path, ext):
    p = tmp_path / f"empty{ext}"
    p.write_bytes(b"")
    load_error(p, "empty file (0 bytes)")


@pytest.mark.parametrize("ext", EXTS)
@pytest.mark.parametrize("seed", range(4))
def test_random_bytes(tmp_path, ext, seed):
    rng = np.random.default_rng(seed)
    p = tmp_path / f"noise{ext}"
    p.write_bytes(rng.integers(0, 256, int(rng.integers(1, 5000)), dtype=np.uint8).tobytes())
    load_error(p)


def test_missing_file_directory_and_unknown_type(tmp_path):
    load_error(tmp_path / "nope.obj", "file not found")
    d = tmp_path / "dir.glb"
    d.mkdir()
    load_error(d, "not a regular file")
    f = tmp_path / "model.fbx"
    f.write_bytes(b"x")
    load_error(f, "unsupported file type '.fbx'", ".glb")


# -- GLB container ---------------------------------------------------------------------------

def test_truncated_glb(tmp_path):
    data = cube_glb(tmp_path).read_bytes()
    for cut in (3, 11, 12, 19, 20, 40, len(data) // 2, len(data) - 1):
        p = tmp_path / f"cut{cut}.glb"
        p.write_bytes(data[:cut])
        load_error(p)
    p = tmp_path / "cut_mid.glb"
    p.write_bytes(data[: len(data) // 2])
    load_error(p, "truncated GLB")


def test_wrong_magic_and_version(tmp_path):
    data = bytearray(cube_glb(tmp_path).read_bytes())
    bad = tmp_path / "magic.glb"
    bad.write_bytes(b"glTX" + bytes(data[4:]))
    load_error(bad, "not a GLB file")
    struct.pack_into("<I", data, 4, 1)
    v1 = tmp_path / "v1.glb"
    v1.write_bytes(bytes(data))
    load_error(v1, "glTF 1.0", "not supported")


def test_chunk_length_lies(tmp_path):
    data = bytearray(cube_glb(tmp_path).read_bytes())
    js = bytearray(data)
    struct.pack_into("<I", js, 12, 10_000_000)  # JSON chunk claims 10 MB
    p = tmp_path / "json_len.glb"
    p.write_bytes(bytes(js))
    load_error(p, "chunk 0 claims 10000000 bytes")
    jl = struct.unpack_from("<I", data, 12)[0]
    bn = bytearray(data)
    struct.pack_into("<I", bn, 20 + jl, 0xFFFFFF00)  # BIN chunk claims 4 GB
    p = tmp_path / "bin_len.glb"
    p.write_bytes(bytes(bn))
    load_error(p, "chunk 1 claims")
    short = bytearray(data)
    struct.pack_into("<I", short, 20 + jl, 8)  # BIN chunk shorter than the buffer
    p = tmp_path / "bin_short.glb"
    p.write_bytes(bytes(short))
    load_error(p, "buffer 0", "byteLength")


# -- JSON ------------------------------------------------------------------------------------

def test_truncated_json(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    p = b.write_gltf(tmp_path / "t.gltf")
    text = p.read_text()
    for cut in (1, 10, len(text) // 2, len(text) - 1):
        p.write_text(text[:cut])
        load_error(p, "invalid glTF JSON")


@pytest.mark.parametrize("doc,fragment", [
    ("[]", "not an object"),
    ('{"asset": {"version": "2.0"}, "x": NaN}', "invalid glTF JSON"),
    ('{"asset": {"version": "1.0"}}', "glTF 1.0 is not supported"),
    ('{"meshes": {"m": {}}, "accessors": {}}', "glTF 1.0"),
    ('{"asset": {}}', "asset.version"),
    ('{"asset": {"version": "3.0"}}', "glTF 3.0 is not supported"),
    ('{"asset": {"version": "2.0"}, "meshes": {}}', "not an array"),
    ('{"asset": {"version": "2.0"}}', "nothing to render"),
    ('{"asset": {"version": "2.0"}, "extensionsRequired": ["KHR_foo_bar", '
     '"KHR_draco_mesh_compression"]}', "requires glTF extension KHR_foo_bar,"),
    ("[" * 100000 + "]" * 100000, "invalid glTF JSON"),
])
def test_bad_json_documents(tmp_path, doc, fragment):
    p = tmp_path / "doc.gltf"
    p.write_text(doc)
    load_error(p, fragment)


def test_non_utf8_json(tmp_path):
    p = tmp_path / "latin.gltf"
    p.write_bytes(b'{"asset": {"version": "2.0", "generator": "\xe9"}}')
    load_error(p, "not UTF-8")


# -- buffers ---------------------------------------------------------------------------------

def test_missing_external_bin(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    p = b.write_gltf(tmp_path / "Box.gltf", bin_name="Box0.bin")
    (tmp_path / "Box0.bin").unlink()
    msg = load_error(p)
    assert msg == "Box.gltf: buffer 0 'Box0.bin' not found"


def test_buffer_shorter_than_bytelength(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    p = b.write_gltf(tmp_path / "s.gltf")
    binp = tmp_path / "s.bin"
    binp.write_bytes(binp.read_bytes()[:20])
    load_error(p, "buffer 0 ('s.bin') has 20 bytes, byteLength says")


def test_accessor_out_of_bounds(tmp_path):
    p = cube_glb(tmp_path)
    tree, binary = read_glb(p)
    tree["accessors"][0]["count"] = 10_000
    write_glb(p, tree, binary)
    load_error(p, "nothing to render", "POSITION accessor 0", "10000 elements need")


def test_bufferless_position_is_zeros(tmp_path):
    p = cube_glb(tmp_path)
    tree, binary = read_glb(p)
    del tree["accessors"][0]["bufferView"]
    write_glb(p, tree, binary)
    load_error(p, "zero-area")
    tree["accessors"][0]["count"] = 10**7
    write_glb(p, tree, binary)
    load_error(p, "without a bufferView")
    tree["accessors"][0]["count"] = 10**9
    write_glb(p, tree, binary)
    load_error(p, "'count' = 1000000000 out of range")


# -- required extensions ---------------------------------------------------------------------

def test_required_extension_unsupported(tmp_path):
    p = cube_glb(tmp_path)
    tree, binary = read_glb(p)
    tree["extensionsUsed"] = tree["extensionsRequired"] = ["EXT_meshopt_compression",
                                                            "KHR_mesh_quantization"]
    write_glb(p, tree, binary)
    msg = load_error(p, "requires glTF extension EXT_meshopt_compression,")
    assert "KHR_mesh_quantization" not in msg  # that one is supported


def test_mesh_quantization_int16_positions(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    pos = b.accessor((v * 2 * 1000).astype(np.int16), ctype=5122)  # not normalised
    m = b.mesh(v, f, attributes={"POSITION": pos})
    b.node(m, scale=[0.001, 0.001, 0.001])
    b.tree["extensionsUsed"] = b.tree["extensionsRequired"] = ["KHR_mesh_quantization"]
    s = load_scene(b.write_glb(tmp_path / "q.glb"))
    np.testing.assert_allclose(s.bounds(), [[-1, -1, -1], [1, 1, 1]], atol=1e-9)


# -- textures --------------------------------------------------------------------------------

def test_missing_texture_renders_untextured(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    tex = b.image_texture(uri="wood.png")
    mat = b.material(name="wood", pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
    b.node(b.mesh(v, f, uvs=v[:, :2] + 0.5, material=mat))
    s = load_scene(b.write_gltf(tmp_path / "t.gltf"))
    assert s.items[0].material.texture is None and s.items[0].uvs is not None
    warned(s, "material 'wood'", "image 0 'wood.png' not found", "untextured")


@pytest.mark.parametrize("w,h,fragment", [(60000, 60000, "header claims over"),
                                          (20000, 10, "header claims 20000x10 pixels"),
                                          (8192, 8192 + 1, "header claims 8192x8193 pixels")])
def test_giant_texture_header_not_decoded(tmp_path, w, h, fragment):
    import tracemalloc

    v, f = cube()
    b = GltfBuilder()
    tex = b.image_texture(png_claiming(w, h))
    mat = b.material(pbrMetallicRoughness={"baseColorTexture": {"index": tex}})
    b.node(b.mesh(v, f, uvs=v[:, :2] + 0.5, material=mat))
    p = b.write_glb(tmp_path / "bomb.glb")
    tracemalloc.start()
    t = time.perf_counter()
    s = load_scene(p)
    dt = time.perf_counter() - t
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    warned(s, fragment, "not decoded")
    assert s.items[0].material.texture is None
    assert peak < 50 * 2**20 and dt < 5.0  # 60000^2 RGBA would be 13 GiB


def test_corrupt_and_ktx2_textures(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    t0 = b.image_texture(b"\x89PNG\r\n\x1a\n" + b"\0" * 40)
    t1 = b.image_texture(b"\xabKTX 20\xbb\r\n\x1a\n" + b"\0" * 80)
    m0 = b.material(name="a", pbrMetallicRoughness={"baseColorTexture": {"index": t0}})
    m1 = b.material(name="b", pbrMetallicRoughness={"baseColorTexture": {"index": t1}})
    b.node(b.mesh(v, f, uvs=v[:, :2], material=m0))
    b.node(b.mesh(v + 2, f, uvs=v[:, :2], material=m1))
    s = load_scene(b.write_glb(tmp_path / "ct.glb"))
    assert len(s.items) == 2 and all(i.material.texture is None for i in s.items)
    warned(s, "material 'a'", "cannot decode image")
    warned(s, "material 'b'", "KTX2")


def test_obj_giant_texture_header(tmp_path):
    (tmp_path / "big.png").write_bytes(png_claiming(70000, 10))
    (tmp_path / "m.mtl").write_text("newmtl m\nKd 1 1 1\nmap_Kd -s 1 1 1 big.png\n")
    (tmp_path / "m.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\n"
        "f 1/1 2/2 3/3\n")
    s = load_scene(tmp_path / "m.obj")
    warned(s, "texture 'big.png'", "70000x10", "not decoded")


# -- geometry cleanup ------------------------------------------------------------------------

def test_nan_positions_drop_touching_faces(tmp_path):
    v, f = cube()
    v = v.copy()
    v[7] = [np.nan, 0, np.inf]
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    s = load_scene(b.write_glb(tmp_path / "nan.glb"))
    touching = int((f == 7).any(axis=1).sum())
    assert s.triangle_count == 12 - touching
    warned(s, f"dropped {touching} triangles touching 1 NaN/Inf vertices")
    assert np.isfinite(s.items[0].positions).all()


def test_zero_area_and_unused_vertices(tmp_path):
    v, f = cube()
    v = np.vstack([v, [[5, 5, 5], [6, 6, 6], [7, 7, 7]]])  # 8, 9, 10: collinear, 10 unused
    f = np.vstack([f, [[0, 0, 1], [8, 9, 8], [0, 1, 1]]])
    b = GltfBuilder()
    b.node(b.mesh(v[:10], f))
    s = load_scene(b.write_glb(tmp_path / "z.glb"))
    assert s.triangle_count == 12
    warned(s, "dropped 3 zero-area triangles")
    assert s.vertex_count == 24  # 8 corners x 3 faces each; 8, 9 dropped with their faces
    np.testing.assert_allclose(s.bounds(), [[-.5, -.5, -.5], [.5, .5, .5]])


def test_collinear_triangle_is_zero_area(tmp_path):
    v = np.array([[0, 0, 0], [1, 1, 1], [2, 2, 2], [0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    b = GltfBuilder()
    b.node(b.mesh(v, [[0, 1, 2], [3, 4, 5]]))
    s = load_scene(b.write_glb(tmp_path / "col.glb"))
    assert s.triangle_count == 1
    warned(s, "dropped 1 zero-area triangles")


def test_indices_out_of_range(tmp_path):
    v, f = cube()
    f = np.vstack([f, [[0, 1, 8], [0, 99, 2]]])
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    s = load_scene(b.write_glb(tmp_path / "oor.glb"))
    assert s.triangle_count == 12
    warned(s, "dropped 2 of 14 triangles with vertex indices out of range (0..7)")


def test_zero_and_nan_normals_repaired(tmp_path):
    v, f = cube()
    n = v / np.linalg.norm(v, axis=1)[:, None]
    n[0] = 0
    n[1] = np.nan
    b = GltfBuilder()
    b.node(b.mesh(v, f, normals=n))
    s = load_scene(b.write_glb(tmp_path / "zn.glb"))
    it = s.items[0]
    warned(s, "repaired 2 zero/NaN normals")
    np.testing.assert_allclose(np.linalg.norm(it.normals, axis=1), 1, atol=1e-6)
    # repaired normals point outward (angle-weighted mean of the adjacent faces)
    assert (np.einsum("ij,ij->i", it.normals, it.positions) > 0).all()


def test_node_scale_zero_skipped_negative_kept(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    m = b.mesh(v, f)
    b.node(m, name="flat", scale=[1, 0, 1])
    b.node(m, name="mirror", scale=[-1, 1, 1], translation=[3, 0, 0])
    b.node(m, name="ok", translation=[-3, 0, 0])
    s = load_scene(b.write_glb(tmp_path / "sc.glb"))
    assert [i.name for i in s.items] == ["mirror", "ok"]
    assert s.items[0].mirrored and not s.items[1].mirrored
    warned(s, "node 'flat'", "zero scale", "skipped")
    b2 = GltfBuilder()
    b2.node(b2.mesh(v, f), scale=[0, 0, 0])
    load_error(b2.write_glb(tmp_path / "allzero.glb"), "nothing to render", "zero scale")


def test_non_finite_matrix_and_cycle(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    m = b.mesh(v, f)
    inner = b.node(m, root=False, scale=[1e200, 1e200, 1e200])
    b.node(None, children=[inner], scale=[1e200, 1e200, 1e200])  # world scale overflows
    a = b.node(m, translation=[5, 0, 0])
    b.tree["nodes"][a]["children"] = [a]  # a cycle
    s = load_scene(b.write_glb(tmp_path / "cyc.glb"))
    assert len(s.items) == 1
    warned(s, "reached twice")
    warned(s, "non-finite transform")


def test_points_and_lines_skipped(tmp_path):
    pts = np.random.default_rng(0).random((10, 3))
    b = GltfBuilder()
    b.node(b.mesh(pts, mode=0))
    b.node(b.mesh(pts, mode=1))
    p = b.write_glb(tmp_path / "pts.glb")
    load_error(p, "nothing to render", "points are not drawn")
    v, f = cube()
    b.node(b.mesh(v, f))
    s = load_scene(b.write_glb(tmp_path / "mixed.glb"))
    assert s.triangle_count == 12
    warned(s, "lines are not drawn")


def test_warnings_are_capped(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    for i in range(100):
        b.node(b.mesh(v, f), scale=[0, 1, 1], name=f"n{i}")
    s = load_scene(b.write_glb(tmp_path / "many.glb"))
    assert len(s.warnings) <= 41 and s.warnings[-1].startswith("... and ")


# -- OBJ -------------------------------------------------------------------------------------

def test_obj_negative_indices_interleaved(tmp_path):
    text = ("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
            "o b\nv 0 0 5\nv 1 0 5\nv 0 1 5\nv 1 1 5\nf -4 -3 -1 -2\n")
    p = tmp_path / "neg.obj"
    p.write_text(text)
    s = load_scene(p)
    assert s.triangle_count == 3
    np.testing.assert_allclose(s.bounds(), [[0, 0, 0], [1, 1, 5]])


def test_obj_mixed_quads_ngons_tabs_and_comments(tmp_path):
    text = ("# comment\n\tv 0 0 0 # trailing\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\n"
            "f\t1 2 3 4\nf 1 2 3\n  f 1 2 3 5 4\n")
    p = tmp_path / "mix.obj"
    p.write_text(text)
    s = load_scene(p)
    assert s.triangle_count == 2 + 1 + 3  # quad, triangle, pentagon (fans)


def test_obj_bad_indices_dropped(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nf 0 1 2\nf 1 2\nf a b c\n"
    p = tmp_path / "bad.obj"
    p.write_text(text)
    s = load_scene(p)
    assert s.triangle_count == 1
    warned(s, "dropped 4 faces with vertex indices out of range or malformed")


def test_obj_out_of_range_positive_index(tmp_path):
    p = tmp_path / "oor.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 77\n")
    s = load_scene(p)
    assert s.triangle_count == 1
    warned(s, "dropped 1 faces")


def test_obj_missing_mtl_and_texture(tmp_path):
    p = tmp_path / "m.obj"
    p.write_text("mtllib nothere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n")
    s = load_scene(p)
    warned(s, "material library 'nothere.mtl' not found")
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\nd 0.5\nmap_Kd tex/none.png\n")
    p.write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl red\n"
                 "f 1/1 2/1 3/1\n")
    s = load_scene(p)
    m = s.items[0].material
    assert m.base_color == (1.0, 0.0, 0.0, 0.5) and m.alpha_mode == "BLEND"
    warned(s, "material 'red': texture 'tex/none.png' not found")


def test_obj_texture_in_subfolder(tmp_path):
    (tmp_path / "tex").mkdir()
    (tmp_path / "tex" / "a b.png").write_bytes(png_bytes(3, 2, (0, 255, 0, 255)))
    (tmp_path / "m.mtl").write_text("newmtl g\nKd 1 1 1\nmap_Kd tex/a b.png\n")
    (tmp_path / "m.obj").write_text(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl g\n"
        "f 1/1 2/2 3/3\n")
    s = load_scene(tmp_path / "m.obj")
    assert s.warnings == []
    assert s.items[0].material.texture.shape == (2, 3, 4)
    np.testing.assert_allclose(s.items[0].uvs, [[0, 0], [1, 0], [0, 1]])


def test_obj_zero_normals_repaired(tmp_path):
    p = tmp_path / "zn.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 1\nf 1//1 2//2 3//2\n")
    s = load_scene(p)
    warned(s, "repaired 1 zero/NaN normals")
    np.testing.assert_allclose(s.items[0].normals, [[0, 0, 1]] * 3, atol=1e-6)


@pytest.mark.parametrize("encoding", ["cp1252", "utf-16-le", "utf-16", "utf-8-sig"])
def test_obj_encodings(tmp_path, encoding):
    text = "# café modèle\no pièce\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    p = tmp_path / "enc.obj"
    p.write_bytes(text.encode(encoding))
    assert load_scene(p).triangle_count == 1


def test_obj_points_only_and_lines(tmp_path):
    p = tmp_path / "pts.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    load_error(p, "nothing to render", "3 points and no faces")
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nf 1 2 3\n")
    s = load_scene(p)
    assert s.triangle_count == 1
    warned(s, "line (l) and point (p) elements are not drawn")


def test_obj_vertex_colors_linear(tmp_path):
    p = tmp_path / "vc.obj"
    p.write_text("v 0 0 0 1 0.5 0\nv 1 0 0 1 0.5 0\nv 0 1 0 1 0.5 0\nf 1 2 3\n")
    c = load_scene(p).items[0].colors
    np.testing.assert_allclose(c[0], [1.0, 0.21404, 0.0, 1.0], atol=1e-4)  # sRGB 0.5 -> 0.214


# -- PLY / STL -------------------------------------------------------------------------------

def test_ply_header_lies(tmp_path):
    p = tmp_path / "lie.ply"
    p.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 100000\n"
                  b"property float x\nproperty float y\nproperty float z\nend_header\n"
                  + b"\0" * 120)
    load_error(p, "cannot read (ValueError: ")  # trimesh's error, via the catch-all


def test_ply_colors(tmp_path):
    v, f = cube()
    hdr = ("ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
           "property float z\nelement face 12\nproperty list uchar int vertex_indices\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
    body = "".join(f"{x} {y} {z}\n" for x, y, z in v)
    body += "".join(f"3 {a} {b} {c} {255 * (k % 2)} 0 0\n" for k, (a, b, c) in enumerate(f))
    p = tmp_path / "fc.ply"
    p.write_text(hdr + body)
    it = load_scene(p).items[0]
    assert it.colors is not None and it.positions.shape[0] == 36  # per-corner colours
    assert set(np.round(it.colors[:, 0], 3)) == {0.0, 1.0}


def test_ply_tristrips_generated(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0], [1, 2, 0]], "<f4")
    strips = np.array([0, 1, 2, 3, -1, 2, 3, 4, 5], "<i4")
    hdr = (b"ply\nformat binary_little_endian 1.0\nelement vertex 6\nproperty float x\n"
           b"property float y\nproperty float z\nelement tristrips 1\n"
           b"property list int int vertex_indices\nend_header\n")
    p = tmp_path / "strips.ply"
    p.write_bytes(hdr + v.tobytes() + struct.pack("<i", strips.size) + strips.tobytes())
    it = load_scene(p).items[0]
    assert it.triangle_count == 4
    pp, fi = it.positions.astype(float), it.indices.astype(int)
    nz = np.cross(pp[fi[:, 1]] - pp[fi[:, 0]], pp[fi[:, 2]] - pp[fi[:, 0]])[:, 2]
    assert (nz > 0).all() or (nz < 0).all()  # consistent winding through the strips


def test_truncated_binary_stl(tmp_path):
    tri = struct.pack("<12fH", *([0.0] * 3 + [0, 0, 0, 1, 0, 0, 0, 1, 0]), 0)
    data = b"\0" * 80 + struct.pack("<I", 1000) + tri * 10
    p = tmp_path / "trunc.stl"
    p.write_bytes(data)
    load_error(p, "truncated binary STL: header says 1000 triangles (50084 bytes), file has 584")
    p.write_bytes(b"\0" * 40)
    load_error(p, "not an STL file")


# -- big mesh --------------------------------------------------------------------------------

def test_big_mesh_1_6m_triangles(tmp_path):
    """1.6M triangles (a 1000 x 800 grid of quads): loads in bounded time and memory. The
    numbers measured for docs/robustness.md come from scripts in that doc."""
    nx, ny = 1001, 801
    v, f = wavy_grid(nx, ny)
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    p = b.write_glb(tmp_path / "big.glb")
    t = time.perf_counter()
    s = load_scene(p)
    dt = time.perf_counter() - t
    assert s.triangle_count == 1_600_000 and s.vertex_count == nx * ny
    assert dt < 30.0, dt
