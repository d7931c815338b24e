"""The reference Canny in 8-bit mode equals OpenCV's ``cv2.Canny(img8, low, high,
L2gradient=True)`` exactly (0 differing pixels) on real images, where ``img8`` is the reference's
rounded blur: the proof that the NMS sectors, tie rules, borders, thresholds and hysteresis are
OpenCV's (``docs/algorithm.md`` stages 3-6)."""

from __future__ import annotations

import io
import json
import struct
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pixelview.params import EdgeParams
from pixelview.reference import edges as E

cv2 = pytest.importorskip("cv2")

from loader_util import MODELS  # noqa: E402

FILES = ["ClearCoatTest/ClearCoatLabels.png", "ClearCoatTest/PlasticWrap_normals.jpg",
         "ClearCoatTest/RoughnessStripes.png", "ClearCoatTest/PartialCoating.png",
         "fuze/fuze uv.jpg", "BoxTextured-glTF/CesiumLogoFlat.png"]
PAIRS = [(40.0, 100.0), (10.0, 30.0), (100.0, 200.0), (33.3, 77.7), (150.0, 60.0), (0.0, 0.0)]


def glb_images(path: Path) -> list[np.ndarray]:
    """The embedded images of a GLB (parsed by hand: header, JSON chunk, BIN chunk)."""
    data = path.read_bytes()
    magic, _version, _length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF"
    jlen, _ = struct.unpack_from("<II", data, 12)
    gltf = json.loads(data[20:20 + jlen])
    blen, _ = struct.unpack_from("<II", data, 20 + jlen)
    binary = data[28 + jlen:28 + jlen + blen]
    out = []
    for img in gltf.get("images", []):
        bv = gltf["bufferViews"][img["bufferView"]]
        off = bv.get("byteOffset", 0)
        raw = binary[off:off + bv["byteLength"]]
        out.append(np.asarray(Image.open(io.BytesIO(raw)).convert("RGB")))
    return out


def real_images() -> list[tuple[str, np.ndarray]]:
    imgs = []
    for f in FILES:
        p = MODELS / f
        if p.exists():
            imgs.append((f, np.asarray(Image.open(p).convert("RGB"))))
    truck = MODELS / "CesiumMilkTruck.glb"
    if truck.exists():
        for i, a in enumerate(glb_images(truck)):
            # the 2048x2048 atlas: its top-left quarter (wheel, grille, logos) keeps it fast
            imgs.append((f"CesiumMilkTruck.glb#image{i}[:1024,:1024]", a[:1024, :1024]))
    return imgs


IMAGES = real_images()


def blurred8(rgb8: np.ndarray) -> np.ndarray:
    return E.gaussian_blur(E.grayscale(rgb8 / 255.0), 3, 1.0, round8=True)


def test_enough_real_images():
    assert len(IMAGES) >= 5, [n for n, _ in IMAGES]


@pytest.mark.parametrize("name,rgb", IMAGES, ids=[n for n, _ in IMAGES])
def test_canny_8bit_equals_cv2_canny_exactly(name, rgb):
    st = E.canny(E.grayscale(rgb / 255.0), EdgeParams(low=PAIRS[0][0], high=PAIRS[0][1],
                                                      canny_8bit=True))
    b = st["blur"]
    img8 = b.astype(np.uint8)
    assert np.array_equal(img8, b)
    total = 0
    for i, (low, high) in enumerate(PAIRS):
        if i == 0:
            got = st["edges"]
        else:   # the same stages as canny(), reusing the blur and the gradients
            n = E.nms(st["gx"], st["gy"], st["magnitude"], low, high, integer=True)
            got = E.hysteresis(n, low, high, integer=True)
        ref = cv2.Canny(img8, low, high, L2gradient=True) > 0
        diff = int(np.count_nonzero(got != ref))
        assert diff == 0, f"{name} low={low} high={high}: {diff} pixels differ"
        total += int(ref.sum())
    assert total > 0, f"{name}: no edges at any threshold, the comparison proves nothing"


def test_canny_8bit_equals_cv2_on_random_and_tiny_images():
    rng = np.random.default_rng(11)
    for trial in range(60):
        H, W = int(rng.integers(1, 24)), int(rng.integers(1, 24))
        kind = trial % 3
        if kind == 0:
            img = rng.integers(0, 256, (H, W)).astype(float)
        elif kind == 1:
            img = np.where(rng.random((H, W)) < 0.3, 220.0, 20.0)
        else:
            img = np.floor(np.add.outer(np.arange(H) * rng.uniform(0, 40),
                                        np.arange(W) * rng.uniform(0, 40))) % 256
        low, high = float(rng.uniform(0, 300)), float(rng.uniform(0, 600))
        gx, gy = E.sobel(img)
        n = E.nms(gx, gy, E.magnitude(gx, gy), low, high, integer=True)
        got = E.hysteresis(n, low, high, integer=True)
        ref = cv2.Canny(img.astype(np.uint8), low, high, L2gradient=True) > 0
        assert np.array_equal(got, ref), (H, W, kind, low, high)


def test_float_mode_matches_cv2_on_8bit_input():
    """Without canny_8bit the blur is not rounded; on an already-8-bit blur input the float
    comparisons (m > low) give OpenCV's result too."""
    name, rgb = IMAGES[0]
    b = blurred8(rgb)
    gx, gy = E.sobel(b)
    m = E.magnitude(gx, gy)
    for low, high in PAIRS:
        got = E.hysteresis(E.nms(gx, gy, m, low, high), low, high)
        ref = cv2.Canny(b.astype(np.uint8), low, high, L2gradient=True) > 0
        assert np.array_equal(got, ref), (name, low, high)


hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings, strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(img=arrays(np.uint8, st.tuples(st.integers(1, 12), st.integers(1, 12))),
       low=st.floats(0, 400), high=st.floats(0, 400))
def test_property_canny_8bit_equals_cv2(img, low, high):
    b = img.astype(float)
    gx, gy = E.sobel(b)
    n = E.nms(gx, gy, E.magnitude(gx, gy), low, high, integer=True)
    got = E.hysteresis(n, low, high, integer=True)
    assert np.array_equal(got, cv2.Canny(img, low, high, L2gradient=True) > 0)
