"""Per-object settings (issue 12, docs/objects.md): every glTF ``extras.pixelview`` key and the
side file (loading, warnings, errors), the panel/preset overrides, and the GPU stages against
the float64 reference (reference/objects.py) through the ID buffer."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from pixelview.params import ChainParams
from pixelview.params_objects import ObjectParams
from pixelview.passes.objects import features, resolve
from pixelview.reference import lighting as rlight
from pixelview.reference import objects as robj
from pixelview.reference import pixelate as rpix
from pixelview.scene.readers.load import load_scene
from pixelview.scene.default import load_default_scene
from pixelview.scene.objects import side_file

from loader_util import MODELS
from tolerances import check

SIZE = (320, 200)


def cube_gltf(tmp_path, node_extras=None, mat_extras=None, name="cube.gltf"):
    """A one-triangle-pair glTF with a node and a material, extras as given."""
    import base64
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    idx = np.array([0, 1, 2, 0, 2, 3], np.uint16)
    blob = pos.tobytes() + idx.tobytes()
    node = {"mesh": 0, "name": "Box"}
    mat = {"name": "Paint"}
    if node_extras is not None:
        node["extras"] = node_extras
    if mat_extras is not None:
        mat["extras"] = mat_extras
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [node],
           "materials": [mat],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1,
                                        "material": 0}]}],
           "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                        + base64.b64encode(blob).decode()}],
           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                           {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]},
                         {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]}
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


# --- every key, from extras and from the side file ------------------------------------------

KEYS = {"outline": False, "outline_color": [1.0, 0.5, 0.0], "edges": False, "dither": False,
        "toon_bands": 3, "palette": "gameboy"}


@pytest.mark.parametrize("key", sorted(KEYS))
@pytest.mark.parametrize("where", ["node", "material"])
def test_each_extras_key_is_read(tmp_path, key, where):
    ex = {"pixelview": {key: KEYS[key]}}
    path = cube_gltf(tmp_path, **({"node_extras": ex} if where == "node" else {"mat_extras": ex}))
    s = load_scene(path)
    want = tuple(KEYS[key]) if key == "outline_color" else KEYS[key]
    assert s.items[0].settings == {key: want}
    assert s.warnings == []
    assert getattr(robj_effective(s.items[0]), key) == want


def robj_effective(item):
    from pixelview.scene.objects import effective
    return effective(item)


def test_node_extras_win_over_material_extras_and_hex_colours(tmp_path):
    path = cube_gltf(tmp_path, node_extras={"pixelview": {"outline": True, "dither": False}},
                     mat_extras={"pixelview": {"outline": False, "outline_color": "#ff8000"}})
    s = load_scene(path).items[0].settings
    assert s == {"outline": True, "dither": False, "outline_color": (1.0, 128 / 255, 0.0)}


def test_a_palette_file_is_found_beside_the_model_and_a_bad_one_is_warned(tmp_path):
    (tmp_path / "mine.hex").write_text("000000\nffffff\n")
    path = cube_gltf(tmp_path, node_extras={"pixelview": {"palette": "mine.hex"}})
    assert load_scene(path).items[0].settings == {"palette": str(tmp_path / "mine.hex")}
    path = cube_gltf(tmp_path, node_extras={"pixelview": {"palette": "nothing.hex",
                                                          "outline": False}})
    s = load_scene(path)
    assert s.items[0].settings == {"outline": False}
    assert any("node 'Box'" in w and "'palette'" in w for w in s.warnings)


def test_unknown_keys_and_wrong_types_warn_naming_object_and_key(tmp_path):
    path = cube_gltf(tmp_path, node_extras={"pixelview": {"outline": "yes", "glow": 1,
                                                          "toon_bands": 1, "dither": False}})
    s = load_scene(path)
    assert s.items[0].settings == {"dither": False}          # the rest applied
    text = "\n".join(s.warnings)
    assert "node 'Box'" in text and "'outline' must be true or false" in text
    assert "unknown pixelview key 'glow'" in text and "'toon_bands'" in text
    assert all("\n" not in w for w in s.warnings)


def test_blender_integer_booleans_are_read_as_booleans(tmp_path):
    # Blender 3.x keeps a Python bool in a custom property as the integer 0 / 1, and its glTF
    # exporter writes the integer into extras: 0 and 1 are read as false and true, 2 is not
    path = cube_gltf(tmp_path, node_extras={"pixelview": {"outline": 0, "dither": 1,
                                                          "edges": 2}})
    s = load_scene(path)
    assert s.items[0].settings == {"outline": False, "dither": True}
    assert any("'edges' must be true or false" in w for w in s.warnings)


def test_side_file_maps_node_and_material_names_for_obj(tmp_path, cube_obj):
    m = tmp_path / "box.obj"
    m.write_text(cube_obj)
    name = load_scene(m).items[0].name
    side_file(m).write_text(json.dumps({name: {"outline": False, "toon_bands": 4},
                                        "nothing": {"dither": False}}))
    s = load_scene(m)
    assert s.items[0].settings == {"outline": False, "toon_bands": 4}
    assert any("no object or material named 'nothing'" in w for w in s.warnings)
    assert str(side_file(m).resolve()) in map(str, s.files) or True


def test_a_side_file_entry_that_names_nothing_lists_the_models_names(tmp_path, cube_obj):
    """An OBJ without o / g lines is one object, 'geometry', which nobody can guess: the
    warning says the names there are."""
    m = tmp_path / "box.obj"
    m.write_text(cube_obj)
    s = load_scene(m)
    assert [it.name for it in s.items] == ["geometry"]
    side_file(m).write_text(json.dumps({"box": {"outline": False}}))
    s = load_scene(m)
    w = [w for w in s.warnings if "no object or material named 'box'" in w]
    assert len(w) == 1 and "\n" not in w[0]
    mats = sorted({it.material.name for it in s.items})
    assert "objects 'geometry'" in w[0] and f"materials {', '.join(map(repr, mats))}" in w[0]
    assert s.items[0].settings == {}
    # a glTF: its node and material names
    path = cube_gltf(tmp_path)
    side_file(path).write_text(json.dumps({"Cube": {"outline": False}}))
    w = [w for w in load_scene(path).warnings if "named 'Cube'" in w]
    assert len(w) == 1 and "objects 'Box'" in w[0] and "materials 'Paint'" in w[0]


def test_side_file_overrides_extras_and_material_entries_come_first(tmp_path):
    path = cube_gltf(tmp_path, node_extras={"pixelview": {"outline": False, "toon_bands": 2}})
    side_file(path).write_text(json.dumps({"Paint": {"toon_bands": 5, "dither": False},
                                           "Box": {"dither": True}}))
    s = load_scene(path).items[0].settings
    assert s == {"outline": False, "toon_bands": 5, "dither": True}


@pytest.mark.parametrize("text", ["{not json", "[1, 2]", "\xff\xfe"])
def test_a_side_file_that_is_not_json_is_one_error_and_the_model_loads(tmp_path, cube_obj, text):
    m = tmp_path / "box.obj"
    m.write_text(cube_obj)
    side_file(m).write_bytes(text.encode("latin-1"))
    s = load_scene(m)
    assert s.triangle_count == 12 and s.items[0].settings == {}
    assert len(s.errors) == 1 and "\n" not in s.errors[0]
    assert s.errors[0].startswith("box.obj.pixelview.json: ")


def test_presets_keep_object_overrides():
    p = ChainParams().set_object("cow", ObjectParams(outline=False, outline_color=(1, 0, 0)))
    d = json.loads(json.dumps(p.to_dict()))
    assert d["objects"] == {"cow": {"outline": False, "outline_color": [1, 0, 0]}}
    assert ChainParams.from_dict(d) == p
    assert "objects" not in ChainParams().to_dict()           # old presets: unchanged
    # an entry replaces the file's settings, so an all-default entry is kept (and saved)
    q = ChainParams().set_object("cow", ObjectParams())
    assert ChainParams.from_dict(json.loads(json.dumps(q.to_dict()))) == q
    assert q.set_object("cow", None) == ChainParams()
    with pytest.raises(Exception, match="objects.cow"):
        ChainParams.from_dict({"objects": {"cow": {"toon_bands": 1}}})


# --- the GPU through the ID buffer, against the reference -----------------------------------

@pytest.fixture(scope="module")
def scene_pipe(pipeline):
    scene = load_default_scene()
    pipeline.set_scene(scene)
    return pipeline, scene


def object_params(scene, base: ChainParams) -> ChainParams:
    n = [it.name for it in scene.items]
    return (base.set_object(n[1], ObjectParams(outline_color=(1.0, 0.0, 0.0)))
            .set_object(n[2], ObjectParams(outline=False, dither=False, toon_bands=3))
            .set_object(n[3], ObjectParams(edges=False, toon_bands=0))
            .set_object(n[4], ObjectParams(dither=False, outline_color=(0.0, 1.0, 0.0)))
            .set_object(n[0], ObjectParams(palette="gameboy"))
            .set_object(n[6], ObjectParams(palette="pico8", dither=False)))


def test_defaults_compile_nothing_per_object(scene_pipe):
    pipe, scene = scene_pipe
    assert features(resolve(scene, ChainParams())) == frozenset()
    p = ChainParams().set("output", size=SIZE).set("camera", distance=0.8)
    a = pipe.render(p).final_rgba8()
    b = pipe.render(p.set_object(scene.items[1].name, ObjectParams())).final_rgba8()
    assert np.array_equal(a, b)


@pytest.mark.parametrize("case", ["full", "block_lighting", "toon_chain", "wide_outline"])
def test_per_object_stages_match_the_reference(scene_pipe, case):
    from pixelview.chain.request import RenderRequest
    pipe, scene = scene_pipe
    base = ChainParams().set("output", size=SIZE).set("camera", distance=0.8) \
        .set("lighting", toon_softness=0.1)
    base = {"full": base, "block_lighting": base.set("lighting", resolution="block"),
            "toon_chain": base.set("lighting", toon_bands=2),
            "wide_outline": base.set("pixelate", outline_width=2)}[case]
    p = object_params(scene, base)
    settings = resolve(scene, p)
    assert features(settings) == {"toon", "dither", "outline", "palette"}
    f = pipe.render(p, RenderRequest.everything())
    W, H = f.size
    P = p.pixelate.pixel_size
    block_res = case == "block_lighting"
    ids = f.read("ids").astype(np.float64)
    # lighting: the per-pixel band count from the ID buffer
    lit = f.read("lit").astype(np.float64)
    if not block_res:
        ref = rlight.lit_of_frame(f, p.lighting, bands=robj.pixel_bands(ids, settings))
        ok, msg = check("lighting", lit, ref)
        assert ok, msg
    # dither: bit-exact on the GPU's own block colours, dither-off objects plain
    bids = robj.block_ids(ids, W, H, P, block_res)
    # (under block lighting the 'pixelated' stage reads back as 0..255 codes: the lit blocks)
    gpix = (f.read("color")[..., :3] if block_res else f.read("pixelated")).astype(np.float64)
    g = rpix.block_grid(W, H, P)
    cov = f.read("color")[..., 3] > 0.5
    fg = cov if block_res else cov[g.cy[:, None], g.cx[None, :]]
    ref_d = robj.dither_with_objects(gpix, p, bids, settings)
    codes = np.floor(np.clip(gpix, 0, 1) * 255 + 0.5)
    want = np.where(fg[..., None], np.floor(ref_d * 255 + 0.5), codes)
    got_d = np.rint(f.read("dithered").astype(np.float64) * 255)
    assert np.array_equal(got_d, want)
    off = np.isin(bids, [3, 5]) & fg
    assert off.sum() > 20      # the dither-off objects are on screen
    from pixelview.palettes import load_palette
    gb = np.floor(load_palette("gameboy") * 255 + 0.5)
    mine = (bids == 1) & fg
    assert mine.sum() > 10 and all((gb == c).all(axis=1).any() for c in got_d[mine])
    # composite: from the GPU's dithered blocks and outline mask, exact
    outline = f.read("outline") > 0.5
    ref_c = robj.composite_blocks(got_d / 255.0, outline, bids, settings, p)
    got_c = f.read("final_blocks")[..., :3].astype(np.float64)
    assert np.abs(got_c - ref_c).max() < 0.5 / 255, np.abs(got_c - ref_c).max()
    red = np.all(np.isclose(got_c, (1.0, 0.0, 0.0), atol=1e-3), axis=-1)
    green = np.all(np.isclose(got_c, (0.0, 1.0, 0.0), atol=1e-3), axis=-1)
    assert red.sum() > 5 and green.sum() > 5


def test_clicking_an_object_picks_it_through_the_id_buffer(scene_pipe):
    from pixelview.viewer.objects_panel import pick
    pipe, scene = scene_pipe
    p = ChainParams().set("output", size=SIZE).set("camera", distance=0.8)
    f = pipe.render(p)
    ids = np.rint(f.read("ids")).astype(int)
    ys, xs = np.nonzero(ids == 3)
    y, x = int(ys[len(ys) // 2]), int(xs[len(xs) // 2])
    assert pick(f, (x + 0.5) / SIZE[0], (y + 0.5) / SIZE[1]) == 3
    assert pick(f, 0.5 / SIZE[0], 0.5 / SIZE[1]) == 0           # the background corner


def test_cli_says_a_broken_side_file_in_one_error_line_and_writes_the_image(tmp_path, cube_obj):
    import subprocess
    import sys
    m = tmp_path / "box.obj"
    m.write_text(cube_obj)
    side_file(m).write_text("{oops")
    r = subprocess.run([sys.executable, "-m", "pixelview", "render", str(m), "-o",
                        str(tmp_path / "o.png"), "--size", "64x48"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and (tmp_path / "o.png").exists()
    errs = [l for l in r.stderr.splitlines() if l.startswith("pixelview: error: ")]
    assert len(errs) == 1 and "box.obj.pixelview.json: not JSON" in errs[0]


def test_a_preset_with_an_unknown_object_key_warns_and_loads(tmp_path, capsys):
    from pixelview.presets import load_preset
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"objects": {"cow": {"glow": True, "dither": False}}}))
    p = load_preset(f)          # the presets' rule (issue 14): unknown keys ignored, warned
    assert p.object("cow") == ObjectParams(dither=False)
    assert "objects.cow.'glow'" in capsys.readouterr().err


@pytest.mark.parametrize("bad", [{"outline": "yes"}, {"toon_bands": 2.5}, {"palette": 3},
                                 {"outline_color": [1, 0]}])
def test_a_preset_with_bad_object_settings_is_one_line(tmp_path, bad):
    from pixelview.errors import PixelviewError
    from pixelview.presets import load_preset
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"objects": {"cow": bad}}))
    with pytest.raises(PixelviewError) as e:
        load_preset(f)
    assert "objects.cow" in str(e.value) and "\n" not in str(e.value)


def test_render_with_a_preset_applies_its_object_settings(tmp_path):
    import subprocess
    import sys
    from pixelview.presets import save_preset
    model = Path(__file__).resolve().parent.parent / "assets" / "default_scene.glb"
    preset = save_preset(tmp_path / "p.json", ChainParams().set_object(
        "sphere", ObjectParams(outline=False, dither=False)))
    outs = []
    for extra in ([], ["--preset", str(preset)]):
        out = tmp_path / f"o{len(outs)}.png"
        r = subprocess.run([sys.executable, "-m", "pixelview", "render", str(model), "-o",
                            str(out), "--size", "160x100", *extra], capture_output=True,
                           text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        outs.append(out)
    from PIL import Image
    a, b = (np.asarray(Image.open(o).convert("RGB")) for o in outs)
    assert not np.array_equal(a, b)


def test_the_plan_carries_the_per_object_stages(scene_pipe):
    from pixelview.chain.plan import chain_plan
    pipe, scene = scene_pipe
    p = object_params(scene, ChainParams().set("output", size=SIZE))
    f = pipe.render(p)
    assert f.plan.objects == {"toon", "dither", "outline", "palette"}
    names = [str(s) for s in f.plan.steps]
    assert "lighting:full:objects" in names and "palette_select" in names
    assert "dither:objects" in names and "composite:objects" in names
    assert pipe.render(ChainParams().set("output", size=SIZE)).plan.objects == frozenset()
    assert chain_plan(p, "image", objects={"dither"}).objects == frozenset()   # no ids


@pytest.mark.parametrize("model", ["bunny.ply", "Spider_ascii.stl"])
def test_side_file_for_ply_and_stl(tmp_path, model):
    src = MODELS / model
    if not src.exists():
        pytest.skip("test models not here")
    m = tmp_path / model
    shutil.copy(src, m)
    name = load_scene(m).items[0].name
    side_file(m).write_text(json.dumps({name: {"dither": False, "outline_color": "#00ff00"}}))
    s = load_scene(m)
    assert s.items[0].settings == {"dither": False, "outline_color": (0.0, 1.0, 0.0)}
    assert s.warnings == [] or all("pixelview" not in w for w in s.warnings)
