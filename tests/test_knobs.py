"""The speed knobs and the plumbing the performance work added: fp16 edge intermediates, the
masked growth hysteresis and its outline codes, the 'both' edge union on its own target,
re-entrant context activation, and dumps that do not make later frames pay for them."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.gpu.context import GPU
from pixelview.params import ChainParams
from pixelview.chain.request import RenderRequest
from pixelview.chain.pipeline import Pipeline

from scenes import primitive_scene

SIZE = (320, 200)

KEEP_ALL = RenderRequest.everything()   # every optional stage (lit, subpixel)


def _render(pipeline, p, request=RenderRequest()):
    if pipeline.scene is None or pipeline.scene.scene.source != "primitives":
        pipeline.set_scene(primitive_scene())
    return pipeline.render(p, request)


def test_fp16_intermediates_are_half_floats_and_close_to_fp32(pipeline):
    p = ChainParams().set("output", size=SIZE)
    a = _render(pipeline, p, KEEP_ALL)
    e32, b32 = a.read("edges").copy(), a.read("blur").copy()
    assert a.stage_texture("blur").dtype == "f4"
    h = _render(pipeline, p.set("edge", precision="fp16"), KEEP_ALL)
    for stage in ("blur", "magnitude", "nms"):
        assert h.stage_texture(stage).dtype == "f2", stage
    # fp16 keeps 11 bits: 0.125 at 255
    assert np.max(np.abs(h.read("blur") - b32)) <= 0.125
    e16 = h.read("edges")
    assert np.count_nonzero(e16 != e32) <= 0.03 * max(1, e32.sum())
    c = _render(pipeline, p, KEEP_ALL)        # back to fp32: the fp32 frame again
    assert c.stage_texture("blur").dtype == "f4"
    assert np.array_equal(c.read("edges"), e32)


def test_capped_growth_matches_the_exact_edges_when_the_cap_is_large(pipeline):
    p = ChainParams().set("output", size=SIZE)
    exact = _render(pipeline, p, KEEP_ALL)
    e, o = exact.read("edges").copy(), exact.read("outline").copy()
    capped = _render(pipeline, p.set("edge", hysteresis_passes=4000), KEEP_ALL)
    assert np.array_equal(capped.read("edges"), e)
    assert np.array_equal(capped.read("outline"), o)   # outline codes = the compute scatter


def test_both_sources_keep_the_full_resolution_edges_valid(pipeline):
    p = ChainParams().set("output", size=SIZE).set("edge", source="both")
    f = _render(pipeline, p, KEEP_ALL)
    edges = f.read("edges")
    assert edges.shape == (SIZE[1], SIZE[0])
    assert f.read("outline").shape == (SIZE[1] // 4, SIZE[0] // 4)
    assert edges.sum() >= f.read("geometry_edges").sum() > 0


def test_a_dump_does_not_stick_to_later_frames(pipeline):
    p = ChainParams().set("output", size=SIZE)
    assert "subpixel" in _render(pipeline, p, KEEP_ALL).stages
    assert "subpixel" not in _render(pipeline, p).stages


def test_nested_activation_keeps_the_context_current():
    gpu = GPU.headless()
    other = GPU.headless(max_version=330)
    try:
        with gpu.activate():
            with gpu.activate():
                gpu.ctx.buffer(reserve=16)
            gpu.ctx.buffer(reserve=16)        # moderngl's own nesting left no context here
            with other.activate():
                other.ctx.buffer(reserve=16)
                with gpu.activate():
                    gpu.ctx.buffer(reserve=16)
                other.ctx.buffer(reserve=16)
            pipe = Pipeline(gpu)
            pipe.release()
            Pipeline(gpu).release()
            assert gpu.ctx.error == "GL_NO_ERROR"
    finally:
        other.release()
        gpu.release()


def test_background_pixels_are_not_shaded_but_have_the_background(pipeline):
    bg = (0.3, 0.1, 0.7)
    p = ChainParams().set("output", size=SIZE, background=bg)
    f = _render(pipeline, p, KEEP_ALL)
    cov = f.read("depth") > 0
    C = f.read("color")
    codes = np.floor(np.asarray(bg) * 255 + 0.5)
    assert np.array_equal(np.rint(C[~cov][:, :3] * 255), np.broadcast_to(codes, (int((~cov).sum()), 3)))
    assert np.all(C[~cov][:, 3] == 0) and np.all(C[cov][:, 3] == 1)
    np.testing.assert_allclose(f.read("gray")[~cov], codes.sum() / 3, rtol=1e-6)
    assert np.all(f.read("lit")[~cov] == 0)


def test_restylize_reruns_the_post_chain_on_the_last_image(pipeline):
    rng = np.random.default_rng(7)
    img = (rng.random((40, 56, 3)) * 255).astype(np.uint8)
    p = ChainParams().set("pixelate", pixel_size=3)
    a = pipeline.stylize(img, p)
    fa = a.read("final").copy()
    b = pipeline.restylize(p)
    assert np.array_equal(b.read("final"), fa)
    c = pipeline.restylize(p.set("dither", levels=2))
    assert c.read("final").shape == fa.shape
    f8 = pipeline.stylize(img.astype(np.float32) / 255.0, p)     # floats and codes agree
    assert np.array_equal(f8.read("final"), fa)


@pytest.mark.parametrize("beta,Ks,Ip", [(b, 10.0, 4.0) for b in (1.0, 7.0, 16.0, 31.0, 32.0, 48.0, 63.0, 64.0, 65.0)]
                         + [(32.0, 10.0, 100.0), (64.0, 10.0, 100.0), (64.0, 0.4, 1.0)])
def test_integer_beta_by_squaring_is_within_the_lighting_tolerance(pipeline, beta, Ks, Ip):
    """Integer beta (1..64) takes the squaring path of lighting.frag, others exp/log."""
    from test_gpu_parity import reference_lit
    from tolerances import check

    p = (ChainParams().set("output", size=SIZE)
         .set("lighting", beta=beta, Ks=Ks, Ip=Ip, lights=8, normalize=False))
    f = _render(pipeline, p, KEEP_ALL)
    ok, msg = check("lighting", f.read("lit"), reference_lit(f, p))
    assert ok, msg
