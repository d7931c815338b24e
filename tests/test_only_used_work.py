"""Only used work (issue 13, docs/performance.md): the full-resolution edge stages shade only the
tiles near covered pixels, lights whose every term is 0 never reach the shader, and only the
shader variants a scene uses are compiled. Skipping changes no byte: every stage of a frame is
compared with the same frame rendered with ``RenderRequest(skip_unused=False)``."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.bench.scenes import default_scene, sphere_scene
from pixelview.gpu.context import read_texture
from pixelview.params import ChainParams
from pixelview.passes.base import TILE
from pixelview.passes.lighting import reaching_lights
from pixelview.chain.request import RenderRequest
from pixelview.scene.lights import place_lights

from scenes import primitive_scene

ALL = RenderRequest.everything(skip_unused=False)
SKIP = RenderRequest.everything()


def stages(frame) -> dict:
    return {n: frame.read(n).copy() for n in frame.stages}


def assert_same_bytes(pipe, params):
    a = stages(pipe.render(params, ALL))
    b = stages(pipe.render(params, SKIP))
    assert a.keys() == b.keys()
    diff = [n for n in a if a[n].tobytes() != b[n].tobytes()]
    assert not diff, f"stages changed by skipping: {diff}"


def base(size, P=4, **edge) -> ChainParams:
    p = ChainParams().set("output", size=size).set("pixelate", pixel_size=P)
    return p.set("edge", **edge) if edge else p


SCENES = {"default": default_scene, "sphere": lambda: sphere_scene(1010),
          "primitives": primitive_scene,
          "small_offset": lambda: primitive_scene(scale=0.3, offset=(1.5, 0.8, 0.0))}
CASES = {
    "paper": {},
    "blur5_8bit": {"blur_size": 5, "canny_8bit": True},
    "blur15": {"blur_size": 15, "sigma": 3.0},
    "growth": {"hysteresis_passes": 4},
    "fp16": {"precision": "fp16"},
    "both_edges": {"source": "both"},
    "geometry_edges": {"source": "geometry"},
    "both_no_ids": {"source": "both", "object_ids": False, "depth_threshold": 0.001},
}


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.parametrize("size", [(640, 360), (333, 217), (37, 23)])
def test_masking_changes_no_byte(pipeline, scene, size):
    pipeline.set_scene(SCENES[scene]())
    for case, edge in CASES.items():
        assert_same_bytes(pipeline, base(size, **edge))
    # a background that is not black, PixelSize 1, block colours that read every pixel
    assert_same_bytes(pipeline, base(size, P=1).set("output", background=(0.8, 0.3, 0.55)))
    assert_same_bytes(pipeline, base(size).set("pixelate", mode="edge_aware"))


def test_masking_changes_no_byte_on_gl33(pipeline33):
    """The GL 3.3 path: texelFetch coverage, growth hysteresis over NMS's own depth mask."""
    pipeline33.set_scene(default_scene())
    for size in ((320, 200), (101, 67)):
        assert_same_bytes(pipeline33, base(size))


def test_nothing_covered(pipeline):
    """No model in view: no tile is shaded, the edge stages are their background values."""
    pipeline.set_scene(primitive_scene(offset=(1e3, 0.0, 0.0)))
    p = base((160, 96)).set("camera", distance=1.0)
    assert_same_bytes(pipeline, p)


def _dilate(mask: np.ndarray, r: int) -> np.ndarray:
    h, w = mask.shape
    p = np.pad(mask, r)
    out = np.zeros_like(mask)
    for dy in range(2 * r + 1):
        for dx in range(2 * r + 1):
            out |= p[dy:dy + h, dx:dx + w]
    return out


@pytest.mark.parametrize("blur", [3, 15])
def test_spans_hold_the_dilated_coverage_and_skip_the_rest(pipeline, blur):
    """Every pixel within blur R + 1 of a covered pixel lies in a shaded span, and the default
    scene at 720p leaves most of the frame out (the point of it)."""
    pipeline.set_scene(default_scene())
    f = pipeline.render(base((1280, 720), blur_size=blur), SKIP)
    covered = f.read("depth") > 0          # rows top down, as read_texture gives them
    need = _dilate(covered, blur // 2 + 1)
    with pipeline.gpu.activate():
        spans = read_texture(pipeline.coverage.spans.texture).reshape(-1, 2)
    shaded = np.zeros_like(need)
    for row, (x0, x1) in enumerate(spans):
        shaded[row * TILE:(row + 1) * TILE, int(x0) * TILE:int(x1) * TILE] = True
    assert not (need & ~shaded).any()
    assert shaded.mean() < 0.5
    assert "coverage" in pipeline.render(base((1280, 720)), SKIP.replace(timing=True)).timings


def test_edge_stages_run_on_spans_only_where_exact(pipeline):
    """The fast path (edges on the block grid) and a 2-D image are not masked."""
    pipeline.set_scene(default_scene())
    fast = pipeline.render(base((320, 200)).set("lighting", resolution="block"),
                           RenderRequest(timing=True))
    assert "coverage" not in fast.timings
    img = np.zeros((40, 60, 3), np.uint8)
    img[10:30, 20:40] = 200
    assert "coverage" not in pipeline.stylize(img, base((60, 40)),
                                              RenderRequest(timing=True)).timings


# -- lights ---------------------------------------------------------------------------------

def test_lights_with_no_term_never_reach_the_shader(pipeline):
    pipeline.set_scene(default_scene())
    dark = base((160, 100)).set("lighting", lights=3, I=0.0, Ks=0.0, ambient=0.3)
    f = pipeline.render(dark, SKIP)
    assert (f.lights, f.lights_shaded) == (3, 0)
    assert any("lighting.frag" in v and "LIGHT_COUNT=0" in v
               for v in pipeline.gpu.shaders.variants())
    assert_same_bytes(pipeline, dark)
    # specular only: the lights still shine (Ip has no falloff)
    spec = dark.set("lighting", Ks=0.4)
    assert pipeline.render(spec, SKIP).lights_shaded == 3
    assert_same_bytes(pipeline, spec)


def test_lit_lights_are_kept_even_when_far():
    """The decision (docs/performance.md): no range, and eq. 2 has no falloff, so a far light
    still changes pixels; only a light whose float32 terms are both 0 is left out."""
    p = ChainParams().lighting.replace(lights=4)
    lights = place_lights(p, np.zeros(3), 1.0)
    far = type(lights)(positions=lights.positions * 1e6, I=lights.I, Ip=lights.Ip)
    assert len(reaching_lights(far, p)) == 4
    off = type(lights)(positions=lights.positions, I=np.array([1.0, 0.0, 0.0, 1e-50]),
                       Ip=np.array([0.0, 0.0, 1.0, 0.0]))
    kept = reaching_lights(off, p)
    assert len(kept) == 2 and list(kept.I) == [1.0, 0.0]


# -- shader variants -------------------------------------------------------------------------

def test_only_the_variants_a_scene_uses_are_compiled():
    """A plain scene compiles no texture, vertex-colour, skin or morph code, no toon, rim or
    object stages, one lighting program (its own GPU: a fresh shader library)."""
    from pixelview.chain.pipeline import headless_pipeline

    with headless_pipeline(sphere_scene(200)) as pipe:
        pipe.render(base((160, 100)))
        made = pipe.gpu.shaders.variants()
        words = {w for v in made for w in v}
        for unused in ("HAS_TEXTURE", "HAS_COLOR", "HAS_UV", "HAS_SKIN", "HAS_MORPH", "RIM",
                       "OBJECT_TOON", "OBJECT_DITHER", "OBJECT_OUTLINE", "WRITE_LIT"):
            assert not any(w == unused or w.startswith(unused + "=") for w in words), unused
        assert not any(f.startswith("deform.") for v in made for f in v)
        assert sum("lighting.frag" in v for v in made) == 1
        assert any("gbuffer.frag" in v for v in made)


def test_the_plan_says_where_the_edge_stages_may_be_masked():
    from pixelview.chain.plan import chain_plan

    p = ChainParams()
    assert chain_plan(p).maskable_edges
    assert not chain_plan(p.set("lighting", resolution="block")).maskable_edges
    assert not chain_plan(p.set("edge", resolution="block")).maskable_edges
    assert chain_plan(p.set("edge", source="geometry")).maskable_edges
    assert not chain_plan(p.set("edge", source="none")).maskable_edges
    assert not chain_plan(p, "image").maskable_edges
