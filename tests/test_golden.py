"""Golden images of the bundled default scene, rendered headless through the whole chain.

Compared on one pinned rasteriser (Mesa llvmpipe, as pygfx and f3d do). **Threshold**: at most
0.5 % of the pixels may differ, and no pixel by more than the size of one dither level step
times 2 per channel (an edge or a dither decision flipping along a silhouette is a few pixels;
anything larger is a regression). A failing case writes ``tests/_failures/<case>-{got,want,diff}.png``
(the diff is white where pixels differ). Regenerate after an intended change with
``PIXELVIEW_REGEN_GOLDEN=1 python -m pytest tests/test_golden.py`` and look at the new images.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pixelview.params import ChainParams
from pixelview.scene.default import load_default_scene

HERE = Path(__file__).parent
GOLDEN = HERE / "golden"
FAILURES = HERE / "_failures"
SIZE = (480, 300)
MAX_DIFF_FRACTION = 0.005

CASES = {
    "default": {},
    "pico8_p3": {"pixelate": {"pixel_size": 3},
                 "dither": {"palette": "pico8", "palette_rule": "segment"}},
    "pico8_p3_pair": {"pixelate": {"pixel_size": 3}, "dither": {"palette": "pico8"}},
    "snap_surface_geometry_outline": {
        "camera": {"projection": "orthographic", "snap": True, "pan_x": 0.3, "distance": 0.7},
        "dither": {"palette": "pico8", "anchor": "surface"}, "edge": {"source": "none"},
        "pixelate": {"geometry_outline": True, "highlight": 0.4}},
    "geometry_edges_ortho": {"edge": {"source": "geometry"},
                             "camera": {"projection": "orthographic", "yaw": -30, "pitch": 35}},
    "paper_dither_block_lighting": {"dither": {"mode": "paper", "levels": 4},
                                    "lighting": {"resolution": "block", "lights": 5}},
}


def params_for(case: str) -> ChainParams:
    return ChainParams().set("output", size=SIZE).apply(CASES[case])


@pytest.fixture(scope="module")
def default_scene(pipeline):
    pipeline.set_scene(load_default_scene())
    return pipeline


@pytest.mark.parametrize("case", sorted(CASES))
def test_golden_image(default_scene, case):
    got = default_scene.render(params_for(case)).final_rgba8()[..., :3]
    path = GOLDEN / f"{case}.png"
    if os.environ.get("PIXELVIEW_REGEN_GOLDEN") or not path.exists():
        if not os.environ.get("PIXELVIEW_REGEN_GOLDEN"):
            pytest.fail(f"no golden image {path.name}: regenerate with PIXELVIEW_REGEN_GOLDEN=1")
        GOLDEN.mkdir(exist_ok=True)
        Image.fromarray(got).save(path)
        pytest.skip(f"regenerated {path.name}")
    want = np.asarray(Image.open(path).convert("RGB"))
    assert want.shape == got.shape
    diff = np.abs(got.astype(int) - want.astype(int)).max(axis=2)
    levels = params_for(case).dither.levels
    step = 255 / (levels - 1)
    fraction = float((diff > 0).mean())
    if fraction > MAX_DIFF_FRACTION or diff.max() > 2 * step + 1:
        FAILURES.mkdir(exist_ok=True)
        Image.fromarray(got).save(FAILURES / f"{case}-got.png")
        Image.fromarray(want).save(FAILURES / f"{case}-want.png")
        Image.fromarray(((diff > 0) * 255).astype(np.uint8)).save(FAILURES / f"{case}-diff.png")
        pytest.fail(f"{case}: {fraction:.3%} of pixels differ (max {MAX_DIFF_FRACTION:.1%}), "
                    f"largest difference {diff.max()}; see {FAILURES}")
