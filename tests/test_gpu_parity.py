"""Every GPU stage against the float64 reference (pixelview.reference), with the tolerances of
tests/tolerances.py. Each stage is fed the GPU's own input of that stage (read back from float
targets), so a stage is judged on its own arithmetic, not on its predecessors' float ties."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.params import ChainParams, toon_thresholds
from pixelview.passes.lighting import toon_defines
from pixelview.chain.plan import chain_plan
from pixelview.reference.chain import post_chain
from pixelview.chain.request import RenderRequest
from pixelview.reference import dither as rdither
from pixelview.reference import edges as redges
from pixelview.reference import lighting as rlight
from pixelview.reference import pixelate as rpix
from pixelview.reference.color import srgb_decode

from scenes import primitive_scene
from tolerances import TOLERANCES, check

SIZE = (320, 200)

KEEP_ALL = RenderRequest.everything()   # every optional stage (lit, subpixel)


def assert_ok(result):
    ok, msg = result
    assert ok, msg


def reference_lit(frame, params: ChainParams) -> np.ndarray:
    """Stage 1 in float64 from the frame's own G-buffer (albedo codes, normals, depth)."""
    return rlight.lit_of_frame(frame, params.lighting)


LIGHTING_CASES = {
    "default": {},
    "half_lambert": {"half_lambert": True},
    "alpha_view": {"alpha": "view"},
    "eight_lights_unnormalised": {"lights": 8, "normalize": False, "I": 0.3},
    "beta_zero": {"beta": 0.0},
    "sharp_beta": {"beta": 512.0, "Ks": 2.0},
    "scatter": {"N": 0.5, "ambient": 0.0, "M": 0.3},
    # docs/toon.md (T1), (T2): smooth band edges and the rim are within the lighting tolerance
    "toon_soft": {"toon_bands": 3, "toon_softness": 0.1},
    "toon_soft_thresholds": {"toon_bands": 4, "toon_thresholds": "0.1,0.5,0.55",
                             "toon_softness": 0.04, "half_lambert": True},
    "rim": {"rim": 1.0, "rim_power": 3.0, "rim_color": (1.0, 0.6, 0.2)},
    "toon_and_rim": {"toon_bands": 2, "toon_softness": 0.05, "rim": 2.0, "rim_power": 8.0},
}


@pytest.fixture(scope="module")
def primitives(pipeline):
    pipeline.set_scene(primitive_scene())
    return pipeline


@pytest.mark.parametrize("case", sorted(LIGHTING_CASES))
def test_lighting_matches_reference(primitives, case):
    p = ChainParams().set("output", size=SIZE).set("lighting", **LIGHTING_CASES[case])
    f = primitives.render(p, KEEP_ALL)
    lit = f.read("lit").astype(np.float64)
    ref = reference_lit(f, p)
    assert (f.read("depth") > 0).mean() > 0.1           # the scene covers the frame
    assert np.isfinite(lit).all()
    assert_ok(check("lighting", lit, ref))


@pytest.mark.parametrize("bands", [2, 3, 5])
def test_hard_toon_bands_match_reference_off_the_band_edges(primitives, bands):
    """Hard band edges (toon_softness 0): float32 and float64 put a pixel whose cos(theta) lies
    within rounding of an edge t_k in different bands. Pixels whose reference value is the same
    with every edge moved by +-1e-4 are within the lighting tolerance; the others (near an
    edge) must equal one of the two references, and are few."""
    p = ChainParams().set("output", size=SIZE).set("lighting", toon_bands=bands)
    f = primitives.render(p, KEEP_ALL)
    lit = f.read("lit").astype(np.float64)
    ts = toon_thresholds(p.lighting)
    moved = [p.set("lighting", toon_thresholds=",".join(f"{t + d:.6f}" for t in ts)).lighting
             for d in (-1e-4, 1e-4)]
    lo, hi = (rlight.lit_of_frame(f, m) for m in moved)
    far = np.all(np.abs(lo - hi) <= 1e-9, axis=-1)
    assert far.mean() > 0.99
    assert_ok(check("lighting", lit[far], lo[far]))
    err = lambda ref: (np.abs(lit - ref) / np.maximum(1.0, np.abs(ref))).max(axis=-1)
    nearest = np.minimum(err(lo), err(hi))[~far]
    assert nearest.size == 0 or nearest.max() <= TOLERANCES["lighting"][1]


def test_toon_and_rim_off_compile_the_papers_program():
    """Off by default: no define, so the paper's chain runs the program it ran before."""
    assert toon_defines(ChainParams().lighting) == {}
    on = ChainParams().lighting.replace(toon_bands=3, rim=0.5)
    assert toon_defines(on) == {"TOON_BANDS": 3, "RIM": True}


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_lighting_matches_reference_for_both_projections(primitives, projection):
    p = ChainParams().set("output", size=SIZE).set("camera", projection=projection, yaw=-60,
                                                   pitch=35)
    f = primitives.render(p, KEEP_ALL)
    assert_ok(check("lighting", f.read("lit"), reference_lit(f, p)))


def post_parity(frame, params: ChainParams, need_edges: bool = True):
    """Stages 2-9 of a frame against the reference, each from the GPU's input of that stage."""
    C = frame.read("color")[..., :3].astype(np.float64)
    cov = frame.read("color")[..., 3] > 0.5
    ep = params.edge
    assert_ok(check("gray", frame.read("gray"), redges.grayscale(C)))
    gray = frame.read("gray").astype(np.float64)
    blur = redges.gaussian_blur(gray, ep.blur_size, ep.sigma, round8=ep.canny_8bit)
    assert_ok(check("blur", frame.read("blur"), blur))
    gblur = frame.read("blur").astype(np.float64)
    gx, gy = redges.sobel(gblur)
    assert_ok(check("gx", frame.read("gx"), gx))
    assert_ok(check("gy", frame.read("gy"), gy))
    mag = redges.magnitude(gx, gy)
    assert_ok(check("magnitude", frame.read("magnitude"), mag))
    Ggx, Ggy, Gmag = (frame.read(k).astype(np.float64) for k in ("gx", "gy", "magnitude"))
    nms = redges.nms(Ggx, Ggy, Gmag, ep.low, ep.high, integer=ep.canny_8bit)
    assert_ok(check("nms", frame.read("nms"), nms))
    edges = redges.hysteresis(frame.read("nms").astype(np.float64), ep.low, ep.high,
                              passes=ep.hysteresis_passes, integer=ep.canny_8bit)
    gedges = frame.read("edges") > 0.5
    assert_ok(check("edges", gedges, edges))
    if need_edges:
        assert gedges.sum() > 50, "the case must have edges to compare"
    sp = redges.subpixel(Ggx, Ggy, Gmag, gedges) if ep.subpixel else np.zeros(gedges.shape + (2,))
    assert_ok(check("subpixel", frame.read("subpixel"), sp, mask=gedges))
    pp = params.pixelate
    pix = rpix.block_colors(C, gedges, pp)
    gpix = frame.read("pixelated").astype(np.float64)
    assert_ok(check("pixelated", gpix, pix))
    W, H = frame.size
    if "outline" in frame.stages:
        # a refined point within float32 rounding of a block boundary may land on either side:
        # the GPU mask must lie between those of the points nudged 1e-4 px either way
        gsp = frame.read("subpixel").astype(np.float64)
        axis = np.where(np.abs(Ggx) >= np.abs(Ggy), 0, 1)
        masks = []
        for nudge in (-1e-4, 0.0, 1e-4):
            s2 = gsp.copy()
            s2[..., 0] += np.where(axis == 0, nudge, 0.0)
            s2[..., 1] += np.where(axis == 1, nudge, 0.0)
            masks.append(rpix.outline_mask(gedges, s2, pp.pixel_size, W, H, 1))
        lo, hi = masks[0] & masks[1] & masks[2], masks[0] | masks[1] | masks[2]
        got = frame.read("outline") > 0.5
        assert np.all(got >= lo) and np.all(got <= hi), "outline blocks off the refined points"
        assert np.array_equal(got[lo == hi], masks[1][lo == hi])
    # dither: bit-exact on the GPU's own block colours; background blocks keep their code
    g = rpix.block_grid(W, H, pp.pixel_size)
    fg = cov[g.cy[:, None], g.cx[None, :]]
    ref_d = rdither.dither(gpix, params.dither)
    codes = np.floor(np.clip(gpix, 0, 1) * 255 + 0.5)
    want = np.where(fg[..., None], np.floor(ref_d * 255 + 0.5), codes)
    got = np.rint(frame.read("dithered").astype(np.float64) * 255)
    assert_ok(check("dithered", got, want))


POST_CASES = {
    "default": {},
    "canny_8bit": {"edge": {"canny_8bit": True}},
    "blur5_sigma1.4": {"edge": {"blur_size": 5, "sigma": 1.4, "low": 20, "high": 50}},
    "average_p3": {"pixelate": {"mode": "average", "pixel_size": 3}},
    "edge_aware_p5": {"pixelate": {"mode": "edge_aware", "pixel_size": 5}},
    "levels2_dither2": {"dither": {"levels": 2, "dither_size": 2}},
    "palette_pico8": {"dither": {"palette": "pico8"}},
    "palette_pico8_segment": {"dither": {"palette": "pico8", "palette_rule": "segment"}},
    "paper_mode": {"dither": {"mode": "paper", "X": 0.5, "strength": 0.8}},
    "no_dither": {"dither": {"mode": "none", "levels": 6}},
    "no_subpixel_wide_outline": {"edge": {"subpixel": False},
                                 "pixelate": {"outline_width": 2}},
}


def with_changes(base: ChainParams, changes: dict) -> ChainParams:
    return base.apply(changes)


@pytest.mark.parametrize("case", sorted(POST_CASES))
def test_post_chain_matches_reference_on_a_render(primitives, case):
    p = with_changes(ChainParams().set("output", size=SIZE), POST_CASES[case])
    f = primitives.render(p, KEEP_ALL)
    post_parity(f, p)


def random_image(rng, w, h):
    """Smooth random blobs plus hard-edged rectangles plus a little noise: natural-ish edges."""
    yy, xx = np.mgrid[0:h, 0:w]
    img = np.zeros((h, w, 3))
    for _ in range(6):
        cx, cy, r = rng.uniform(0, w), rng.uniform(0, h), rng.uniform(8, 40)
        img += rng.uniform(0, 0.5, 3) * np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * r * r))[..., None]
    for _ in range(8):
        x0, y0 = rng.integers(0, w - 8), rng.integers(0, h - 8)
        img[y0:y0 + rng.integers(4, 40), x0:x0 + rng.integers(4, 40)] = rng.uniform(0, 1, 3)
    img += rng.normal(0, 0.01, img.shape)
    return (np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8)


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("case", ["default", "canny_8bit", "edge_aware_p5", "palette_pico8"])
def test_post_chain_matches_reference_on_random_images(pipeline, seed, case):
    rng = np.random.default_rng(seed)
    img = random_image(rng, int(rng.integers(60, 200)), int(rng.integers(60, 160)))
    p = with_changes(ChainParams(), POST_CASES[case])
    f = pipeline.stylize(img, p)
    f = pipeline.stylize(img, p, KEEP_ALL)
    assert np.array_equal(np.rint(f.read("color")[..., :3] * 255), img)
    post_parity(f, p)


def test_gl33_path_equals_compute_path(pipeline, pipeline33):
    """The forced OpenGL 3.3 path (growth hysteresis, gathers by texelFetch, outline gather)
    gives the same frame as the compute path."""
    scene = primitive_scene()
    pipeline.set_scene(scene)
    pipeline33.set_scene(scene)
    p = ChainParams().set("output", size=SIZE)
    a = pipeline.render(p, KEEP_ALL)
    b = pipeline33.render(p, KEEP_ALL)
    for k in ("lit", "gray", "blur", "magnitude"):
        np.testing.assert_allclose(a.read(k), b.read(k), rtol=0, atol=1e-4, err_msg=k)
    assert np.array_equal(a.read("edges"), b.read("edges"))
    np.testing.assert_allclose(a.read("subpixel"), b.read("subpixel"), atol=1e-5)
    assert np.array_equal(a.read("outline"), b.read("outline"))
    assert np.array_equal(a.read("final"), b.read("final"))
    assert pipeline33.edges.hysteresis.last_passes > 0
    assert not pipeline33.gpu.compute and pipeline.gpu.compute


@pytest.mark.parametrize("palette", ["", "pico8"])
@pytest.mark.parametrize("edge_res", ["full", "block"])
@pytest.mark.parametrize("source", ["image", "geometry", "both"])
def test_the_gpu_and_the_reference_execute_one_plan(primitives, source, edge_res, palette):
    """The frame's own plan object drives the float64 chain: the same stages run, on the same
    grids, and give the same outline blocks and final image (up to float ties of refined
    points: 0.2 % of the blocks, 0.5 % of the pixels; measured 0 on these cases)."""
    p = (ChainParams().set("output", size=SIZE).set("edge", source=source, resolution=edge_res)
         .set("dither", palette=palette))
    f = primitives.render(p, KEEP_ALL)
    assert f.plan == chain_plan(p, "gbuffer", KEEP_ALL.keep)
    C = f.read("color")[..., :3].astype(np.float64)
    cov = f.read("color")[..., 3] > 0.5
    geometry = {k: f.read(k).astype(np.float64) for k in ("depth", "normal", "ids")}
    ref = post_chain(C, p, coverage=cov, geometry=geometry, plan=f.plan)
    assert ("outline" in f.stages) == f.plan.outline
    got = f.read("outline") > 0.5
    assert got.shape == ref["outline"].shape
    assert np.mean(got != ref["outline"]) <= 0.002
    assert ("subpixel" in f.stages) == (f.plan.keep_subpixel and f.plan.canny)
    d = np.abs(f.read("final")[..., :3].astype(np.float64) - ref["final"][..., :3])
    assert np.mean(np.any(d > 0.5 / 255, axis=-1)) <= 0.005


@pytest.mark.parametrize("seed", [1, 2])
def test_an_image_plan_drives_the_reference_too(pipeline, seed):
    rng = np.random.default_rng(seed)
    img = random_image(rng, 120, 90)
    p = ChainParams().set("edge", resolution=("full", "block")[seed % 2])
    f = pipeline.stylize(img, p)
    assert f.plan == chain_plan(p, "image") and f.plan.lighting is None
    ref = post_chain(img / 255.0, p, plan=f.plan)
    assert np.mean((f.read("outline") > 0.5) != ref["outline"]) <= 0.002
    d = np.abs(f.read("final")[..., :3].astype(np.float64) - ref["final"][..., :3])
    assert np.mean(np.any(d > 0.5 / 255, axis=-1)) <= 0.005
