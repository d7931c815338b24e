"""Issue 25 item 1's rules, checked on the real pipeline: every typed step (pixelview/steps.py)
has one runner whose only public entry is ``run(step, ctx)`` (the drawing primitives are
private to it or passes of their own); the float64 reference names every step type; and no step
reads a parameter the plan decided from (the choice is on the step, docs/architecture.md)."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np
import pytest

from pixelview.chain import steps as S
from pixelview.chain.executor import execute
from pixelview.params import ChainParams
from pixelview.passes.base import Pass
from pixelview.chain.plan import chain_plan
from pixelview.reference.chain import STEPS as REFERENCE_STEPS
from pixelview.chain.request import RenderRequest
from scenes import primitive_scene

STEP_TYPES = {c for c in vars(S).values()
              if isinstance(c, type) and issubclass(c, S.Step) and c is not S.Step}

#: what a runner may offer beside ``run``: the release of its GPU objects, the frame sweep
RUNNER_METHODS = {"run", "release", "sweep"}

#: fields the plan tests that a step still reads as a value, with why
VALUES = {
    "dither.palette": "the palette's name or file to load (the plan only asks: 'auto'?)",
    "art.hue_shift": "the hue shift's strength (the plan only asks: > 0?)",
}

SIZE = (160, 100)
REQUEST = RenderRequest.everything().replace(skip_unused=True)

#: parameter sets that run every step type and each choice of the edge, outline and art steps
CASES = {
    "paper": {},
    "fast": {"lighting": {"resolution": "block"}, "edge": {"source": "both"}},
    "block edges, geometry from full resolution": {
        "edge": {"resolution": "block", "source": "both"}},
    "capped growth, edge-aware": {"edge": {"hysteresis_passes": 3, "subpixel": False},
                                  "pixelate": {"mode": "edge_aware"}},
    "geometry outline, block anchor": {"pixelate": {"geometry_outline": True,
                                                    "highlight": 0.3},
                                       "dither": {"anchor": "block"}},
    "surface anchor, block lighting": {"lighting": {"resolution": "block"},
                                       "dither": {"anchor": "surface"}},
    "art, auto palette": {"art": {"pixel_perfect": True, "hue_shift": 0.5, "flat_fill": 2,
                                  "line_color": "selout"},
                          "dither": {"palette": "auto"}},
    "PixelSize 1, world anchor": {"pixelate": {"pixel_size": 1}, "dither": {"anchor": "world"}},
}


def _params(case: dict) -> ChainParams:
    p = ChainParams().set("output", size=SIZE)
    for stage, fields in case.items():
        p = p.set(stage, **fields)
    return p


def _public_methods(cls) -> set[str]:
    names = set()
    for klass in cls.__mro__:
        if klass in (object, Pass):     # the base's primitives (fullscreen, shade, release)
            continue
        for name, value in vars(klass).items():
            if not name.startswith("_") and (inspect.isfunction(value) or
                                             isinstance(value, (staticmethod, classmethod))):
                names.add(name)
    return names


class _Reads:
    """Parameters that note every field read through them (``stage.field``)."""

    def __init__(self, obj, stage: str, log: set) -> None:
        self._obj, self._stage, self._log = obj, stage, log

    def __getattr__(self, name: str):
        value = getattr(self._obj, name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            return _Reads(value, name, self._log)      # a stage of ChainParams
        self._log.add(f"{self._stage}.{name}" if self._stage else name)
        return value


def _decided(params: ChainParams, source: str) -> set[str]:
    """The parameter fields ``chain_plan`` reads for ``params``: its choices."""
    log: set = set()
    chain_plan(_Reads(params, "", log), source, REQUEST.keep)
    return log


def test_every_step_type_has_one_runner_and_a_reference(pipeline):
    assert set(pipeline.runners) == STEP_TYPES
    assert set(REFERENCE_STEPS) == STEP_TYPES


def test_a_runner_offers_run_only(pipeline):
    for step_type, runner in pipeline.runners.items():
        extra = _public_methods(type(runner)) - RUNNER_METHODS
        assert not extra, f"{type(runner).__name__} runs {step_type.__name__} and offers " \
                          f"{sorted(extra)}: make them private or a pass of their own"


def test_the_cases_run_every_step_type():
    seen = {type(s) for case in CASES.values() for s in chain_plan(
        _params(case), "gbuffer", REQUEST.keep, objects=("dither", "palette")).steps}
    seen |= {type(s) for s in chain_plan(ChainParams(), "image").steps}
    assert seen == STEP_TYPES


def _run(pipe, params, image=None) -> tuple[set, object]:
    """The fields the steps of ``params`` read through ``ctx.params``, and the frame."""
    log: set = set()
    with pipe.gpu.activate():
        if image is None:
            ctx = pipe.scene_context(params, REQUEST)
        else:
            ctx = pipe.image_context(image, (image.shape[1], image.shape[0]), params, REQUEST)
        ctx.params = _Reads(ctx.params, "", log)
        execute(ctx.plan, pipe.runners, ctx)
    return log, ctx.frame


@pytest.mark.parametrize("case", sorted(CASES))
def test_no_step_reads_what_the_plan_decided(pipeline, case):
    pipeline.set_scene(primitive_scene())
    p = _params(CASES[case])
    reads, frame = _run(pipeline, p)
    again = (reads & _decided(p, "gbuffer")) - set(VALUES)
    assert not again, f"steps re-read what the plan decided: {sorted(again)}"
    # the same frame as a plain render: the recording changed nothing
    assert np.array_equal(frame.final_rgba8(), pipeline.render(p).final_rgba8())


def test_no_step_reads_what_the_plan_decided_on_an_image(pipeline):
    rng = np.random.default_rng(3)
    img = (rng.random((90, 120, 4)) * 255).astype(np.uint8)
    img[..., 3] = 255
    for p in (ChainParams(), ChainParams().set("edge", resolution="block")
              .set("art", flat_fill=2, hue_shift=0.3)):
        reads, frame = _run(pipeline, p, img)
        assert not (reads & _decided(p, "image")) - set(VALUES)
        assert np.array_equal(frame.final_rgba8(), pipeline.stylize(img, p).final_rgba8())


def test_no_step_reads_what_the_plan_decided_on_gl33(pipeline33):
    """The growth hysteresis (GL 3.3), exact and capped."""
    pipeline33.set_scene(primitive_scene())
    for passes in (0, 4):
        p = _params({"edge": {"hysteresis_passes": passes}})
        reads, _ = _run(pipeline33, p)
        assert not (reads & _decided(p, "gbuffer")) - set(VALUES)
