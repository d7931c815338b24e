"""Invariants and external truths, checked on the GPU chain itself (the reference has its own):
the edge map equals OpenCV's on real images, a disk's edges lie in its ring, a constant grey
dithered to 2 levels lights the k smallest matrix entries of each 8x8 tile, sub-pixel points lie
on synthetic straight edges, and the stage parity holds on renders of the real test models."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from pixelview.params import ChainParams
from pixelview.chain.request import RenderRequest
from pixelview.reference.dither import BAYER_PAPER
from pixelview.reference.synthetic import disk_coverage, edge_line, halfplane_coverage
from pixelview.scene.readers.load import load_scene

from test_gpu_parity import post_parity, reference_lit
from test_reference_opencv import IMAGES
from tolerances import check

from loader_util import MODELS  # noqa: E402

KEEP_ALL = RenderRequest.everything()   # every optional stage (lit, subpixel)


def test_there_are_at_least_five_real_images_with_edges():
    with_edges = [n for n, img in IMAGES
                  if (cv2.Canny(cv2.GaussianBlur(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY), (3, 3), 1),
                                40, 100, L2gradient=True) > 0).sum() > 100]
    assert len(with_edges) >= 5, with_edges


@pytest.mark.parametrize("name,img", IMAGES, ids=[n for n, _ in IMAGES])
@pytest.mark.parametrize("low,high", [(40, 100), (20, 60), (33.3, 77.7)])
def test_gpu_canny_8bit_equals_opencv(pipeline, name, img, low, high):
    """With edge.canny_8bit the GPU edge map is cv2.Canny(blur8, low, high, L2gradient=True) on
    the same 8-bit input (the GPU's own rounded blur): identical pixel for pixel."""
    p = ChainParams().set("edge", canny_8bit=True, low=low, high=high)
    f = pipeline.stylize(img, p)
    blur8 = f.read("blur")
    assert np.array_equal(blur8, np.rint(blur8)) and blur8.max() <= 255
    want = cv2.Canny(blur8.astype(np.uint8), low, high, L2gradient=True) > 0
    got = f.read("edges") > 0.5
    ok, msg = check("edges", got, want)
    assert ok, msg
    assert int((got != want).sum()) == 0, "not a single pixel may differ in 8-bit mode"


def test_gpu_disk_edges_lie_in_the_ring(pipeline):
    W = H = 96
    cx, cy, R = 47.3, 48.6, 30.0
    cov = disk_coverage(W, H, cx, cy, R)
    img = np.repeat((40 + 180 * cov)[..., None], 3, axis=2)
    img = np.floor(img + 0.5).astype(np.uint8)
    f = pipeline.stylize(img, ChainParams(), KEEP_ALL)
    ys, xs = np.nonzero(f.read("edges") > 0.5)
    assert len(xs) > 2 * math.pi * R * 0.8        # the whole rim is found
    r = np.hypot(xs - cx, ys - cy)
    assert np.all(np.abs(r - R) <= 1.5)
    sp = f.read("subpixel")
    rr = np.hypot(xs + sp[ys, xs, 0] - cx, ys + sp[ys, xs, 1] - cy)
    assert np.abs(rr - R).mean() < np.abs(r - R).mean()   # refinement moves points onto it
    assert np.abs(rr - R).mean() < 0.15


@pytest.mark.parametrize("grey", [0, 20, 60, 128, 190, 254, 255])
@pytest.mark.parametrize("dither_size", [1, 2])
def test_gpu_constant_grey_lights_the_k_smallest_entries(pipeline, grey, dither_size):
    img = np.full((64, 64, 3), grey, np.uint8)
    p = (ChainParams().set("dither", levels=2, dither_size=dither_size)
         .set("pixelate", pixel_size=1, outline=False).set("edge", source="none"))
    f = pipeline.stylize(img, p)
    on = f.read("dithered")[..., 0] > 0.5
    cell = np.arange(64) // dither_size % 8
    entries = BAYER_PAPER[cell[:, None], cell[None, :]]
    lit = np.unique(entries[on])
    # the lit set is exactly the k smallest entries: 1..k
    assert np.array_equal(lit, np.arange(1, len(lit) + 1))
    assert np.all(on == (entries <= len(lit)))
    if grey == 0:
        assert len(lit) == 0
    if grey == 255:
        assert len(lit) == 64


def test_gpu_dither_count_grows_with_the_grey(pipeline):
    counts = []
    p = (ChainParams().set("dither", levels=2).set("pixelate", pixel_size=1, outline=False)
         .set("edge", source="none"))
    for grey in range(0, 256, 5):
        f = pipeline.stylize(np.full((16, 16, 3), grey, np.uint8), p)
        counts.append(int((f.read("dithered")[:8, :8, 0] > 0.5).sum()))
    assert counts == sorted(counts) and counts[0] == 0 and counts[-1] == 64


def test_gpu_subpixel_on_anti_aliased_straight_edges(pipeline):
    """The GPU on 8-bit images of exact-area anti-aliased edges at 9 angles: mean |error| and
    bias of the refined points (docs/subpixel.md has the float64 study)."""
    rng = np.random.default_rng(5)
    S = 48
    maes, biases = [], []
    for angle in (0.0, 10.0, 22.5, 31.4, 37.0, 45.0, 57.3, 67.5, 80.0):
        errs = []
        for off in rng.uniform(-0.5, 0.5, 6):
            line = edge_line(S, S, angle, float(off))
            grey = 64 + 128 * halfplane_coverage(S, S, line)
            img = np.repeat(np.floor(grey + 0.5)[..., None], 3, axis=2).astype(np.uint8)
            f = pipeline.stylize(img, ChainParams(), KEEP_ALL)
            e = f.read("edges") > 0.5
            sp = f.read("subpixel")
            ys, xs = np.nonzero(e)
            keep = (xs >= 4) & (xs < S - 4) & (ys >= 4) & (ys < S - 4)
            xs, ys = xs[keep], ys[keep]
            errs.append(line.signed_distance(xs + sp[ys, xs, 0], ys + sp[ys, xs, 1]))
        e = np.concatenate(errs)
        maes.append(float(np.abs(e).mean()))
        biases.append(float(e.mean()))
    print("mean |error| per angle:", np.round(maes, 4), "bias:", np.round(biases, 4))
    assert np.mean(maes) <= 0.05
    assert max(abs(b) for b in biases) <= 0.01


MODEL_FILES = ["BoxTextured-glTF/BoxTextured.gltf", "CesiumMilkTruck.glb", "fuze/fuze.obj",
               "tinyobjloader/cornell_box.obj", "featuretype.STL", "bunny.ply",
               "one_face_mirror/one_face_123_mirror.gltf", "ClearCoatTest/ClearCoatTest.gltf"]


@pytest.mark.parametrize("rel", MODEL_FILES)
def test_stage_parity_on_renders_of_the_test_models(pipeline, rel):
    pipeline.set_scene(load_scene(MODELS / rel))
    p = ChainParams().set("output", size=(200, 150)).set("lighting", lights=3)
    f = pipeline.render(p, KEEP_ALL)
    ok, msg = check("lighting", f.read("lit"), reference_lit(f, p))
    assert ok, f"{rel}: {msg}"
    post_parity(f, p, need_edges=False)
