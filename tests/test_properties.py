"""Property tests (hypothesis): random parameter vectors, drawn from the schema's own ranges and
choices, and random images, through the GPU chain and the float64 reference. Every output is
finite and in range, and the GPU stays within tests/tolerances.py of the reference."""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pixelview.params import ChainParams, DitherParams, EdgeParams, LightingParams, PixelateParams
from pixelview.chain.request import RenderRequest

from scenes import primitive_scene
from test_gpu_parity import post_parity, reference_lit
from test_stability import assert_finite_and_in_range
from tolerances import check

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])

# practical bounds where the schema's range is wider than a test frame needs
CAPS = {("edge", "hysteresis_passes"): 64, ("edge", "low"): 300.0, ("edge", "high"): 600.0,
        ("pixelate", "pixel_size"): 12, ("dither", "dither_size"): 8, ("edge", "blur_size"): 7,
        ("lighting", "lights"): 16, ("lighting", "beta"): 512.0, ("lighting", "I"): 4.0,
        ("lighting", "Ip"): 4.0, ("lighting", "Ks"): 4.0}
SKIP = {("edge", "source"), ("edge", "resolution"), ("lighting", "resolution"),
        ("edge", "precision"), ("dither", "palette"),   # approximation knob: tests/test_knobs.py
        # these need a 3-D model (a G-buffer), as edge.source = geometry does
        ("pixelate", "geometry_outline"), ("dither", "anchor"),
        # the surface texels too (tests/test_texels.py)
        ("pixelate", "grid")}

KEEP_ALL = RenderRequest.everything()   # every optional stage (lit, subpixel)


def field_strategy(stage: str, f: dataclasses.Field):
    m = f.metadata
    default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
    if m.get("choices"):
        return st.sampled_from(m["choices"])
    if isinstance(default, bool):
        return st.booleans()
    if isinstance(default, tuple):
        return st.tuples(*[st.floats(0.0, 1.0)] * len(default))
    if isinstance(default, str):     # free text (toon thresholds): validated by its own tests
        return st.just(default)
    lo, hi = m.get("lo"), m.get("hi")
    hi = min(hi, CAPS.get((stage, f.name), hi))
    if isinstance(default, int):
        s = st.integers(int(lo), int(hi))
        if f.name == "blur_size":
            return s.map(lambda v: v | 1)
        if f.name == "toon_bands":          # 0 (off) or 2..16: one band is no banding
            return s.filter(lambda v: v != 1)
        return s
    return st.floats(float(lo), float(hi), allow_nan=False, allow_infinity=False)


def params_strategy(cls, stage: str):
    fields = {f.name: field_strategy(stage, f) for f in dataclasses.fields(cls)
              if (stage, f.name) not in SKIP}
    return st.fixed_dictionaries(fields).map(lambda kw: cls(**kw))


@st.composite
def images(draw):
    h = draw(st.integers(8, 48))
    w = draw(st.integers(8, 64))
    seed = draw(st.integers(0, 2 ** 31 - 1))
    rng = np.random.default_rng(seed)
    kind = draw(st.sampled_from(["noise", "blocks", "constant", "gradient"]))
    if kind == "noise":
        img = rng.integers(0, 256, (h, w, 3))
    elif kind == "blocks":
        img = np.repeat(np.repeat(rng.integers(0, 256, (h // 4 + 1, w // 4 + 1, 3)), 4, 0), 4, 1)
    elif kind == "constant":
        img = np.full((h, w, 3), rng.integers(0, 256))
    else:
        img = np.linspace(0, 255, w)[None, :, None] * np.ones((h, 1, 3))
    return np.ascontiguousarray(img[:h, :w]).astype(np.uint8)


@SETTINGS
@given(img=images(), edge=params_strategy(EdgeParams, "edge"),
       pix=params_strategy(PixelateParams, "pixelate"), dit=params_strategy(DitherParams, "dither"),
       palette=st.sampled_from(["", "", "pico8", "gameboy", "grey4"]))
def test_random_parameters_and_images(pipeline, img, edge, pix, dit, palette):
    p = ChainParams(edge=edge, pixelate=pix, dither=dit.replace(palette=palette))
    f = pipeline.stylize(img, p, KEEP_ALL)
    assert_finite_and_in_range(f)
    h, w = img.shape[:2]
    assert f.read("final").shape == (h, w, 4)
    post_parity(f, p, need_edges=False)


@SETTINGS
@given(light=params_strategy(LightingParams, "lighting"), yaw=st.floats(-180, 180),
       pitch=st.floats(-89, 89), ortho=st.booleans())
def test_random_lighting_parameters(pipeline, light, yaw, pitch, ortho):
    if pipeline.scene is None or pipeline.scene.scene.source != "primitives":
        pipeline.set_scene(primitive_scene())
    p = (ChainParams(lighting=light).set("output", size=(96, 64))
         .set("camera", yaw=yaw, pitch=pitch,
              projection="orthographic" if ortho else "perspective"))
    f = pipeline.render(p, KEEP_ALL)
    assert_finite_and_in_range(f)
    ok, msg = check("lighting", f.read("lit"), reference_lit(f, p))
    assert ok, msg
