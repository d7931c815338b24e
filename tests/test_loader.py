"""load_scene on the real corpus (../shared/testdata/models beside the repository or $PIXELVIEW_TESTDATA, see its SOURCES.md) and on
ordinary generated files: geometry, transforms, materials, UVs, normals, the default scene."""

from __future__ import annotations

import subprocess
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from pixelview.errors import LoadError
from pixelview.scene.readers.load import load_scene
from pixelview.scene.default import default_scene_path, load_default_scene

from loader_util import MODELS, GltfBuilder, cube, model, png_bytes


def load_error(path, *fragments) -> LoadError:
    with pytest.raises(LoadError) as ei:
        load_scene(path)
    msg = str(ei.value)
    assert "\n" not in msg
    assert msg.startswith(path.name + ": "), msg
    for f in fragments:
        assert f in msg, msg
    return ei.value


def world_positions(item):
    p = item.positions.astype(np.float64)
    return p @ item.transform[:3, :3].T + item.transform[:3, 3]


def check_items(scene):
    """Invariants of the DrawItem contract."""
    for k, it in enumerate(scene.items, start=1):
        n = it.positions.shape[0]
        assert it.object_id == k
        assert it.positions.dtype == np.float32 and it.positions.shape == (n, 3)
        assert it.normals.dtype == np.float32 and it.normals.shape == (n, 3)
        assert it.indices.dtype == np.uint32 and it.indices.shape[1] == 3
        assert it.indices.size and int(it.indices.max()) < n
        assert it.transform.dtype == np.float64 and it.transform.shape == (4, 4)
        assert np.isfinite(it.positions).all() and np.isfinite(it.normals).all()
        ln = np.linalg.norm(it.normals, axis=1)
        assert np.all((np.abs(ln - 1) < 1e-4) | (ln == 0))
        # re-centred: the bbox centre of the local positions is the origin
        c = 0.5 * (it.positions.min(axis=0) + it.positions.max(axis=0))
        assert np.abs(c).max() <= 1e-6 * max(1.0, float(np.abs(it.positions).max()))
        # every vertex is used
        assert np.unique(it.indices).size == n
        if it.uvs is not None:
            assert it.uvs.dtype == np.float32 and it.uvs.shape == (n, 2)
        if it.colors is not None:
            assert it.colors.dtype == np.float32 and it.colors.shape == (n, 4)
        tex = it.material.texture
        if tex is not None:
            assert tex.dtype == np.uint8 and tex.ndim == 3 and tex.shape[2] == 4
            assert it.uvs is not None


# -- glTF / GLB, real files ----------------------------------------------------------------

@pytest.mark.parametrize("rel", ["BoxTextured-glTF/BoxTextured.gltf",
                                 "BoxTextured-glTF-Embedded/BoxTextured.gltf"])
def test_box_textured(rel):
    s = load_scene(model(rel))
    check_items(s)
    assert s.warnings == []
    assert len(s.items) == 1 and s.triangle_count == 12
    np.testing.assert_allclose(s.bounds(), [[-.5, -.5, -.5], [.5, .5, .5]], atol=1e-6)
    it = s.items[0]
    assert it.material.texture.shape == (211, 211, 4)


def test_box_textured_uv_convention():
    """The logo's sky (blue, top rows of the PNG) must be at the top of each side face: UVs
    are v-up (OpenGL) and texture row 0 is the image's top row."""
    s = load_scene(model("BoxTextured-glTF/BoxTextured.gltf"))
    it = s.items[0]
    tex = it.material.texture
    h, w = tex.shape[:2]
    p = world_positions(it)
    n = it.normals @ it.transform[:3, :3].T
    side = np.abs(n[:, 1]) < 0.5
    top, bottom = side & (p[:, 1] > 0.4), side & (p[:, 1] < -0.4)

    def sample(u, v):  # GL_REPEAT, v = 0 at the bottom row
        row = int(np.clip((1.0 - v % 1.0) * h, 0, h - 1))
        col = int(np.clip(u % 1.0 * w, 0, w - 1))
        return tex[row, col, :3].astype(int)

    assert top.sum() == 8 and bottom.sum() == 8
    # sample 15% inside the face from its top / bottom edge, at the middle of the face in u
    for uv in it.uvs[top]:
        sky = sample(0.5, uv[1] - 0.15)
        assert sky[2] > sky[1] + 40 and sky[2] > sky[0] + 40, sky      # blue
    for uv in it.uvs[bottom]:
        grass = sample(0.5, uv[1] + 0.15)
        assert grass[1] > grass[2] + 40 and grass[1] > grass[0], grass  # green


def test_milk_truck_node_hierarchy():
    s = load_scene(model("CesiumMilkTruck.glb"))
    check_items(s)
    assert s.warnings == []
    # mesh 1 (the wheels) is instanced by two nodes: both items share their arrays
    wheels = [i for i in s.items if i.material.name == "wheels"]
    assert len(wheels) == 2
    assert wheels[0].positions is wheels[1].positions
    # the two axles sit 2.785 apart along x (node translations -1.352 and +1.433)
    cx = sorted(i.world_bounds().mean(axis=0)[0] for i in wheels)
    assert cx[1] - cx[0] == pytest.approx(1.43267 + 1.35233, abs=1e-3)
    assert sum(i.material.texture is not None for i in s.items) == 3
    np.testing.assert_allclose(s.bounds()[1] - s.bounds()[0], [4.869, 2.653, 2.792], atol=2e-3)


def test_clearcoat_many_primitives():
    s = load_scene(model("ClearCoatTest/ClearCoatTest.gltf"))
    check_items(s)
    assert len(s.items) == 27 and s.triangle_count == 37116


def test_draco_box_decoded():
    s = load_scene(model("Box_Draco.glb"))
    check_items(s)
    assert s.triangle_count == 12 and s.vertex_count == 24
    np.testing.assert_allclose(s.bounds(), [[-.5, -.5, -.5], [.5, .5, .5]], atol=1e-6)
    assert s.items[0].material.base_color[:3] == pytest.approx((0.8, 0.0, 0.0))


def test_sparse_accessor_applied():
    s = load_scene(model("SimpleSparseAccessor/SimpleSparseAccessor.gltf"))
    check_items(s)
    ext = s.bounds()[1] - s.bounds()[0]
    np.testing.assert_allclose(ext, [6.0, 4.0, 0.0], atol=1e-6)


def test_mode5_strips_merged():
    s = load_scene(model("mode5.gltf"))
    check_items(s)
    assert s.triangle_count == 2786
    # 412 strip primitives merged per node and material; only referenced vertices kept
    assert len(s.items) < 412 and s.vertex_count < 104696 // 10


def test_negative_scale_mirrored():
    s = load_scene(model("one_face_mirror/one_face_123_mirror.gltf"))
    it = s.items[0]
    assert s.triangle_count == 1 and it.mirrored
    np.testing.assert_allclose(s.bounds(), [[-3, -0.109982, 0], [-1, -0.01, 0]], atol=1e-5)


def test_texture_transform_sheen_cloth():
    s = load_scene(model("SheenCloth.glb"))
    check_items(s)
    it = s.items[0]
    assert s.triangle_count == 115200 and it.material.texture is not None
    # KHR_texture_transform scale (30, -30): u spans 30x the raw range
    assert np.ptp(it.uvs[:, 0]) > 10.0


def test_far_from_origin_keeps_precision():
    s = load_scene(model("switzerland_0_0_0/0.gltf"))
    check_items(s)
    assert any("points" in w for w in s.warnings)
    c, r = s.center_radius()
    assert np.linalg.norm(c) > 4e6
    it = s.items[0]
    # local float32 coordinates are small; the 4.6e6 offset lives in the float64 transform
    assert np.abs(it.positions).max() <= 0.51 * np.ptp(it.positions, axis=0).max() + 1e-3
    assert np.abs(it.transform[:3, 3]).max() > 1e6


@pytest.mark.parametrize("rel,fragment", [
    ("BoxMeshopt.glb", "EXT_meshopt_compression"),
    ("CesiumBalloonKTX2.glb", "KHR_texture_basisu"),
    ("gltf1/box-textured-binary.glb", "glTF 1.0"),
    ("validator/empty_file.glb", "empty file"),
    ("validator/invalid_magic.glb", "not a GLB file"),
    ("validator/truncated_chunk_data.glb", "truncated GLB"),
    ("validator/index_buffer_degenerate_triangle.gltf", "zero-area"),
    ("BoxWithInfinites.glb", "NaN/Inf"),
])
def test_refused_real_files(rel, fragment):
    load_error(model(rel), fragment)


def test_missing_bin_message():
    e = load_error(model("MissingBin/BoxTextured.gltf"))
    assert str(e) == "BoxTextured.gltf: buffer 0 'BoxTextured0.bin' not found"


# -- OBJ, real files -----------------------------------------------------------------------

def test_obj_uvs_without_material_no_fake_texture():
    s = load_scene(model("spot.obj"))
    check_items(s)
    it = s.items[0]
    assert s.triangle_count == 5856 and it.uvs is not None
    assert it.material.texture is None
    assert s.warnings == []


def test_obj_mtl_texture_with_space_in_name():
    s = load_scene(model("fuze/fuze.obj"))
    check_items(s)
    it = s.items[0]
    assert it.material.texture.shape == (1024, 1024, 4)
    assert it.material.base_color == (1.0, 1.0, 1.0, 1.0)  # "Tr 1" read as opaque
    assert s.warnings == []


def test_obj_cornell_materials_and_quads():
    s = load_scene(model("tinyobjloader/cornell_box.obj"))
    check_items(s)
    assert s.triangle_count == 36
    colors = {i.material.name: i.material.base_color for i in s.items}
    assert set(colors) == {"white", "red", "green", "light"}
    assert colors["red"][0] > 0.5 and colors["red"][1] < 0.1


def test_obj_utf16():
    s = load_scene(model("box_UTF16BE.obj"))
    assert s.triangle_count == 12
    np.testing.assert_allclose(s.bounds()[1] - s.bounds()[0], [1, 1, 1], atol=1e-6)


def test_obj_nan_tokens():
    s = load_scene(model("tinyobjloader/test-nan.obj"))
    check_items(s)
    assert s.triangle_count == 34
    assert any("dropped 2 triangles touching 4 NaN/Inf vertices" in w for w in s.warnings)


def test_obj_ngon_and_missing_mtl():
    s = load_scene(model("polygonfaces.obj"))
    assert s.triangle_count == 3
    assert any("material library 'surface.mtl' not found" in w for w in s.warnings)


def test_obj_quads_catmark():
    s = load_scene(model("tinyobjloader/catmark_torus_creases0.obj"))
    assert s.triangle_count == 64


def test_obj_no_material_library():
    s = load_scene(model("tinyobjloader/missing_material_file.obj"))
    assert s.triangle_count == 36
    assert any("names no material library" in w for w in s.warnings)


def test_obj_missing_texture_warns():
    s = load_scene(model("mat_test/mat_test.obj"))
    check_items(s)
    assert len(s.items) == 7
    assert any("texture 'black.png' not found" in w for w in s.warnings)
    assert all(i.material.texture is None for i in s.items)


def test_obj_non_manifold():
    s = load_scene(model("non_manifold_wrap.obj"))
    check_items(s)
    assert s.triangle_count == 12


# -- PLY / STL, normals ----------------------------------------------------------------------

def _deviation_deg(item):
    """Angle (degrees) between each triangle corner's vertex normal and its face normal."""
    p = item.positions.astype(np.float64)
    f = item.indices.astype(np.int64)
    fn = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
    fn /= np.linalg.norm(fn, axis=1)[:, None]
    cos = np.einsum("mkc,mc->mk", item.normals[f].astype(np.float64), fn)
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


def _flat_fraction(item):
    """Fraction of triangle corners whose vertex normal equals the face normal (within 1 deg)."""
    return float((_deviation_deg(item) < 1.0).mean())


def test_cad_stl_flat_with_sharp_edges():
    s = load_scene(model("featuretype.STL"))
    check_items(s)
    it = s.items[0]
    assert s.triangle_count == 3476
    # split at the sharp edges: no corner normal is bent more than 5 degrees off its facet
    # (averaging across the part's 90 degree edges would bend them by 45 degrees and more)
    assert _deviation_deg(it).max() < 6.0
    welded = np.unique(it.positions, axis=0).shape[0]
    assert it.positions.shape[0] > 1.3 * welded


def test_bunny_smooth():
    s = load_scene(model("bunny.ply"))
    check_items(s)
    it = s.items[0]
    assert s.triangle_count == 16301
    assert _flat_fraction(it) < 0.1 and np.median(_deviation_deg(it)) > 3.0
    assert s.vertex_count < 1.2 * 8171


def test_ascii_stl():
    s = load_scene(model("Spider_ascii.stl"))
    check_items(s)
    np.testing.assert_allclose(s.bounds()[1] - s.bounds()[0], [6.23, 8.0, 3.299], atol=2e-3)


def test_ply_tristrips_decoded():
    s = load_scene(model("igea.ply"))
    check_items(s)
    it = s.items[0]
    # 373830 strip indices in one strip -> at most 373828 triangles, minus degenerate joins
    assert 260000 < s.triangle_count <= 373828
    assert it.positions.shape[0] >= 134000
    f = it.indices
    assert not ((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])).any()
    np.testing.assert_allclose(s.bounds()[1] - s.bounds()[0], [0.06911, 0.09934, 0.09908],
                               atol=1e-4)


# -- generated, ordinary ---------------------------------------------------------------------

def test_generated_cube_outward_normals(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    b.node(b.mesh(v, f))
    s = load_scene(b.write_glb(tmp_path / "cube.glb"))
    check_items(s)
    it = s.items[0]
    assert it.positions.shape[0] == 24  # split at the 90 degree edges
    p, fi = it.positions.astype(np.float64), it.indices.astype(np.int64)
    vol = np.einsum("ij,ij->i", p[fi[:, 0]], np.cross(p[fi[:, 1]], p[fi[:, 2]])).sum() / 6
    assert vol == pytest.approx(1.0)
    centroid = p[fi].mean(axis=1)
    assert (np.einsum("mkc,mc->mk", it.normals[fi], centroid) > 0).all()
    assert not it.material.double_sided  # glTF default: single-sided


def test_generated_trs_and_hierarchy(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    m = b.mesh(v, f)
    child = b.node(m, root=False, translation=[1, 0, 0])
    b.node(None, children=[child], scale=[2, 2, 2],
           rotation=[0, np.sin(np.pi / 4), 0, np.cos(np.pi / 4)])  # 90 deg about y
    s = load_scene(b.write_gltf(tmp_path / "h.gltf"))
    # child at x=1 in the parent -> rotated to z=-1, scaled x2 -> centre (0, 0, -2), size 2
    np.testing.assert_allclose(s.bounds(), [[-1, -1, -3], [1, 1, -1]], atol=1e-9)


def test_generated_strip_and_fan(tmp_path):
    quad = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)
    b = GltfBuilder()
    b.node(b.mesh(quad, [0, 1, 2, 3], mode=5))
    b.node(b.mesh(quad + [0, 0, 1], [0, 1, 3, 2], mode=6))
    s = load_scene(b.write_glb(tmp_path / "sf.glb"))
    assert [i.triangle_count for i in s.items] == [2, 2]
    for it in s.items:  # both wind counter-clockwise seen from +z
        p, fi = it.positions.astype(np.float64), it.indices.astype(np.int64)
        nz = np.cross(p[fi[:, 1]] - p[fi[:, 0]], p[fi[:, 2]] - p[fi[:, 0]])[:, 2]
        assert (nz > 0).all()


def test_generated_material_fields(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    tex = b.image_texture(png_bytes(2, 2, (10, 20, 30, 255)))
    mat = b.material(name="m", doubleSided=True, alphaMode="MASK", alphaCutoff=0.25,
                     pbrMetallicRoughness={"baseColorFactor": [0.1, 0.2, 0.3, 0.4],
                                           "baseColorTexture": {"index": tex}})
    uv = np.c_[v[:, 0] + 0.5, v[:, 1] + 0.5]
    colors = np.c_[np.linspace(0, 1, 8), np.zeros(8), np.ones(8)]
    b.node(b.mesh(v, f, uvs=uv, colors=colors, material=mat))
    s = load_scene(b.write_glb(tmp_path / "mat.glb"))
    check_items(s)
    it = s.items[0]
    m = it.material
    assert m.base_color == pytest.approx((0.1, 0.2, 0.3, 0.4))
    assert m.double_sided and m.alpha_mode == "MASK" and m.alpha_cutoff == 0.25
    assert m.texture.shape == (2, 2, 4) and tuple(m.texture[0, 0]) == (10, 20, 30, 255)
    # COLOR_0 (VEC3 float) -> linear RGBA float, alpha 1; UV v flipped to v-up
    assert set(np.round(it.colors[:, 2], 6)) == {1.0} and set(it.colors[:, 3]) == {1.0}
    assert sorted(set(np.round(it.colors[:, 0], 4))) == pytest.approx(
        sorted(set(np.round(colors[:, 0], 4))), abs=1e-4)
    top = it.positions[:, 1] > 0
    assert np.allclose(it.uvs[top, 1], 0.0) and np.allclose(it.uvs[~top, 1], 1.0)


def test_generated_normalized_colors_and_texcoord1(tmp_path):
    v, f = cube()
    b = GltfBuilder()
    tex = b.image_texture(png_bytes(2, 2))
    mat = b.material(pbrMetallicRoughness={"baseColorTexture": {
        "index": tex, "texCoord": 1,
        "extensions": {"KHR_texture_transform": {"offset": [0.5, 0], "scale": [2, 2]}}}})
    uv0 = np.zeros((8, 2))
    uv1 = np.c_[v[:, 0] + 0.5, v[:, 2] + 0.5]
    col = np.full((8, 4), 255)
    col[:, 0] = 128
    b.node(b.mesh(v, f, material=mat, attributes={
        "TEXCOORD_0": b.accessor(uv0), "TEXCOORD_1": b.accessor(uv1),
        "COLOR_0": b.accessor(col, ctype=5121, normalized=True)}))
    b.tree["extensionsUsed"] = b.tree["extensionsRequired"] = ["KHR_texture_transform"]
    s = load_scene(b.write_glb(tmp_path / "n.glb"))
    it = s.items[0]
    np.testing.assert_allclose(it.colors[:, 0], 128 / 255, atol=1e-6)
    # TEXCOORD_1 with offset (0.5, 0) and scale 2 applied in glTF space, then v -> 1 - v
    raw_u = np.round(it.positions[:, 0] + 0.5)
    np.testing.assert_allclose(it.uvs[:, 0], 2 * raw_u + 0.5, atol=1e-6)
    raw_v = np.round(it.positions[:, 2] + 0.5)
    np.testing.assert_allclose(it.uvs[:, 1], 1 - 2 * raw_v, atol=1e-6)


def test_generated_file_normals_kept(tmp_path):
    v, f = cube()
    n = v / np.linalg.norm(v, axis=1)[:, None]  # deliberately smooth normals on a cube
    b = GltfBuilder()
    b.node(b.mesh(v, f, normals=n))
    s = load_scene(b.write_glb(tmp_path / "n.glb"))
    it = s.items[0]
    assert it.positions.shape[0] == 8
    np.testing.assert_allclose(np.abs(it.normals), 1 / np.sqrt(3), atol=1e-6)


def test_obj_far_from_origin_precision(tmp_path):
    """Vertices 4.6e6 from the origin with millimetre detail survive the float32 cast."""
    v, f = cube()
    v = v * 0.01 + [4.6e6, -3.1e6, 2.2e6]
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in v]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    p = tmp_path / "far.obj"
    p.write_text("\n".join(lines) + "\n")
    s = load_scene(p)
    it = s.items[0]
    world = world_positions(it)
    # every world vertex matches one input vertex to 1e-7 m (float32 alone would give ~0.5 m)
    d = np.abs(world[:, None, :] - v[None]).max(axis=2).min(axis=1)
    assert d.max() < 1e-7


# -- the default scene -----------------------------------------------------------------------

def test_default_scene():
    path = default_scene_path()
    assert path.is_file() and path.stat().st_size < 2 * 1024 * 1024
    s = load_default_scene()
    check_items(s)
    assert s.warnings == []
    assert len(s.items) >= 6
    assert [i.object_id for i in s.items] == list(range(1, len(s.items) + 1))
    assert sum(i.material.texture is not None for i in s.items) >= 1
    assert sum(i.colors is not None for i in s.items) >= 1
    colours = {tuple(np.round(i.material.base_color, 2)) for i in s.items}
    assert len(colours) >= 6
    # curved and flat surfaces: the sphere is smooth, the ground and cube are flat
    flat = {i.name: _flat_fraction(i) for i in s.items}
    assert flat["sphere"] < 0.05 and flat["cube"] == 1.0 and flat["ground"] == 1.0


def test_default_scene_path_in_wheel_layout(tmp_path):
    """Installed as a wheel, the assets live in pixelview/assets (pyproject force-include)."""
    repo = Path(__file__).resolve().parent.parent
    site = tmp_path / "site"
    shutil.copytree(repo / "pixelview", site / "pixelview",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (site / "pixelview" / "assets").mkdir()
    shutil.copy(repo / "assets" / "default_scene.glb", site / "pixelview" / "assets")
    out = subprocess.run(
        [sys.executable, "-c", "from pixelview.scene.default import default_scene_path as p; "
         "print(p())"], cwd=tmp_path, env={"PYTHONPATH": str(site)}, capture_output=True,
        text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert Path(out.stdout.strip()) == site / "pixelview" / "assets" / "default_scene.glb"


def test_closed_meshes_are_culled_open_ones_stay_double_sided(pipeline):
    """OBJ/PLY/STL carry no double-sided flag: a closed, consistently outward-wound mesh is drawn
    single-sided (half the raster work, docs/benchmarks.md), anything else double-sided; culling
    a closed mesh changes no pixel."""
    import dataclasses

    import numpy as np

    from pixelview.params import ChainParams
    from pixelview.scene.readers.load import load_scene
    from pixelview.scene.model import Scene

    closed = {"featuretype.STL", "spot.obj", "fuze/fuze.obj", "box_UTF16BE.obj"}
    open_ = {"bunny.ply", "tinyobjloader/cornell_box.obj", "non_manifold_wrap.obj",
             "Spider_ascii.stl"}
    for rel in closed | open_:
        s = load_scene(MODELS / rel)
        assert all(not it.material.double_sided for it in s.items) == (rel in closed), rel
    s = load_scene(MODELS / "featuretype.STL")
    both = Scene(items=[dataclasses.replace(it, material=dataclasses.replace(
        it.material, double_sided=True)) for it in s.items])
    p = ChainParams().set("output", size=(160, 100)).set("camera", yaw=120, pitch=-30)
    images = []
    for scene in (s, both):
        pipeline.set_scene(scene)
        images.append(pipeline.render(p).final_rgba8())
    assert np.array_equal(images[0], images[1])
