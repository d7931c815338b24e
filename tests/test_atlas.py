"""Atlas batching of sprite frames (issue 21 items 1-2; docs/sprites.md "Atlas batching"): a
sheet rendered on atlas pages is byte for byte the sheet rendered one frame at a time, on every
shared animated model, on both GL paths, with buffers, trim, named and auto palettes and the
chain's styles; the plans and frames that cannot share a page are rendered alone (and are
identical too); the page cap splits a sheet into pages; ``--jobs`` and the viewer's export
batch the same way."""

from __future__ import annotations

import numpy as np
import pytest

from loader_util import MODELS
from pixelview.sprites import atlas, render as sprites
from pixelview import styles
from pixelview.params import ChainParams
from pixelview.chain.plan import chain_plan
from pixelview.chain.request import RenderRequest
from pixelview.scene.readers.load import load_scene
from pixelview.testing.cli import run_cli

ANIMATED = MODELS / "animated"
LUMBERJACK = ANIMATED / "lumberjack" / "lumberjack.glb"
#: every shared animated model that renders (joints_weights_complex has points only)
MODELS_ANIMATED = sorted(p for p in ANIMATED.glob("*/*.gl*")
                         if p.suffix in (".glb", ".gltf") and "joints_weights" not in p.name)


def params(**sp):
    sp = {"directions": 2, "sprite_size": 32, "clips": "all", "fps": 2.0, **sp}
    return ChainParams().apply(sprites.SPRITE_DEFAULTS).set("sprites", **sp)


def both(pipe, p, tmp_path, **kw):
    """The sheet one frame at a time and on atlas pages (``page_pixels`` in kw or the
    default)."""
    pages = kw.pop("page_pixels", atlas.PAGE_PIXELS)
    a = sprites.render_sheet(pipe, p, "m", hex_path=tmp_path / "a.hex", page_pixels=0, **kw)
    b = sprites.render_sheet(pipe, p, "m", hex_path=tmp_path / "b.hex", page_pixels=pages,
                             **kw)
    return a, b


def assert_same(a, b) -> None:
    assert a.image.shape == b.image.shape
    diff = (a.image != b.image).any(-1)
    assert not diff.any(), f"{int(diff.sum())} sheet pixels differ, first at " \
                           f"{tuple(int(v) for v in np.argwhere(diff)[0][::-1])}"
    assert a.layers.keys() == b.layers.keys()
    for k in a.layers:
        assert np.array_equal(a.layers[k], b.layers[k]), k
    assert a.depth_range == b.depth_range and a.tags == b.tags and a.info == b.info

    def rows(sheet):
        return [(f.name, f.rect, f.offset, f.source, f.start, f.end, f.pivot) for f in
                sheet.frames]
    assert rows(a) == rows(b)
    assert (a.palette is None) == (b.palette is None)
    if a.palette is not None:
        assert np.array_equal(a.palette, b.palette)


def batched_share(pipe, p) -> float:
    """The share of the sheet's frames that went on a page (not alone)."""
    setup = sprites._SheetSetup(pipe, p)
    with setup as sp:
        cells, _ = sprites.views(sp)
        jobs = sprites._frame_jobs(pipe, sp, cells, setup.clips, setup.animated, False)
        out = atlas.render_cells(pipe, jobs, setup.request)
    return sum(c.batched for c in out) / len(out)


@pytest.mark.parametrize("style", ["defaults", styles.SPRITES_DEFAULT])
@pytest.mark.parametrize("model", MODELS_ANIMATED, ids=lambda m: m.stem)
def test_every_shared_animated_model_batches_to_the_same_bytes(pipeline, model, style,
                                                                tmp_path):
    """The chain's defaults and the command's default style (its geometry outlines)."""
    pipeline.set_scene(load_scene(model))
    p = params() if style == "defaults" else params().apply(styles.style_changes(style))
    a, b = both(pipeline, p, tmp_path, want_buffers=True)
    assert_same(a, b)


def test_the_lumberjack_at_64_px_mostly_goes_on_pages(pipeline, tmp_path):
    """64 px, PixelSize 4, with geometry outlines on the paper path: the frames really share
    pages (a test of the batch, not of the fallback), and the sheet is the one made frame by
    frame."""
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = params(sprite_size=64, fps=3.0, clips="Walk,Poses").set(
        "pixelate", geometry_outline=True)
    assert batched_share(pipeline, p) >= 0.9
    assert_same(*both(pipeline, p, tmp_path))


@pytest.mark.parametrize("model", [LUMBERJACK, ANIMATED / "AnimatedMorphSphere" /
                                   "AnimatedMorphSphere.gltf"], ids=lambda m: m.stem)
def test_the_gl33_path_batches_to_the_same_bytes(pipeline33, model, tmp_path):
    pipeline33.set_scene(load_scene(model))
    assert_same(*both(pipeline33, params(), tmp_path, want_buffers=True))


#: the chain's styles and knobs that change what the post stages see (a new style is added
#: here: its stages must keep the tiles apart, atlas.reach)
STYLES = {
    "paper": {},
    "toon_rim": {"lighting": {"toon_bands": 3, "rim": 0.5}},
    "fast_path": {"lighting": {"resolution": "block"}, "edge": {"resolution": "block"}},
    "block_edges": {"edge": {"resolution": "block"}},
    "geometry_edges": {"edge": {"source": "both"}},
    "geometry_only": {"edge": {"source": "geometry"}},
    "no_edges": {"edge": {"source": "none"}},
    "wide_blur_outline": {"edge": {"blur_size": 7, "sigma": 2.0},
                          "pixelate": {"outline_width": 2}},
    "edge_aware_8bit": {"pixelate": {"mode": "edge_aware"}, "edge": {"canny_8bit": True}},
    "low_zero_growth": {"edge": {"low": 0.0, "hysteresis_passes": 3}},
    "paper_dither": {"dither": {"mode": "paper", "dither_size": 2}},
    "average_pixel_1": {"pixelate": {"mode": "average", "pixel_size": 1}},
    "named_palette": {"dither": {"palette": "pico8"}},
    "auto_palette": {"dither": {"palette": "auto", "auto_colors": 6}},
    "geometry_outline": {"pixelate": {"geometry_outline": True, "highlight": 0.5}},
    "geometry_outline_block_lit": {"pixelate": {"geometry_outline": True},
                                   "lighting": {"resolution": "block"}},
}
#: and every shipped style (pixelview/style_presets): the art stages' lines, fills and hues
STYLES.update({f"style_{n}": styles.style_changes(n) for n in styles.names()})


@pytest.mark.parametrize("style", sorted(STYLES))
def test_every_style_batches_to_the_same_bytes(pipeline, style, tmp_path):
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = params(clips="Walk", fps=3.0).apply(STYLES[style])
    a, b = both(pipeline, p, tmp_path, want_buffers=True)
    assert_same(a, b)
    if style == "auto_palette":
        assert (tmp_path / "a.hex").read_bytes() == (tmp_path / "b.hex").read_bytes()


@pytest.mark.parametrize("change", [
    {"edge": {"source": "none"}}, {"edge": {"resolution": "block"}},
    {"lighting": {"resolution": "block"}, "edge": {"resolution": "block"}}],
    ids=["no_edges", "block_edges", "block_lighting"])
def test_plans_without_a_full_resolution_edge_stage_go_on_pages_too(pipeline, change,
                                                                    tmp_path):
    """The clean style's chain (no edge stage) and the block-grid ones: once refused (a frame's
    copy cost more than its share of the page's post chain), on pages since a sheet is
    rendered pose by pose (docs/benchmarks.md, "Sprite baking on atlas pages")."""
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = params(clips="Walk", fps=2.0, sprite_size=64).apply(change)
    plan = chain_plan(sprites.sprite_params(p), "gbuffer")
    assert atlas.batch_refusal(p, plan, RenderRequest()) is None
    assert batched_share(pipeline, p) >= 0.5
    assert_same(*both(pipeline, p, tmp_path))


@pytest.mark.parametrize("change,why", [
    ({"dither": {"anchor": "block"}}, "dither anchor"),
    ({"dither": {"anchor": "surface"}}, "dither anchor")])
def test_plans_that_see_the_camera_are_rendered_alone_and_identical(pipeline, change, why,
                                                                    tmp_path):
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = params(clips="Walk", fps=2.0).apply(change)
    plan = chain_plan(sprites.sprite_params(p), "gbuffer")
    assert why in atlas.batch_refusal(p, plan, RenderRequest())
    assert batched_share(pipeline, p) == 0.0
    assert_same(*both(pipeline, p, tmp_path))


def test_frames_whose_model_reaches_the_border_are_rendered_alone(pipeline, tmp_path):
    """Zoomed in, the model crosses every frame's border: each such frame is rendered alone
    (a page would give its border the neighbours' background, not its own clamped pixels)."""
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = params(clips="Walk", fps=2.0).set("camera", distance=0.45)
    assert batched_share(pipeline, p) < 1.0
    assert_same(*both(pipeline, p, tmp_path))


def test_a_small_page_cap_splits_the_sheet_into_pages(pipeline, tmp_path):
    pipeline.set_scene(load_scene(LUMBERJACK))
    p = params(clips="Walk", fps=4.0)          # 2 directions x 4 frames of 128 x 128 px
    lay = atlas.layout((128, 128), 8 * 4, 8, 3 * 128 * 128)
    assert lay.per_page == 3 and lay.size[0] * lay.size[1] <= 3 * 128 * 128
    assert_same(*both(pipeline, p, tmp_path, page_pixels=3 * 128 * 128))
    assert atlas.layout((128, 128), 32, 8, 128 * 128) is None     # one tile: frame by frame


def test_a_block_lit_page_stays_within_the_largest_output():
    """Under block lighting a tile texel is a block: the page's screen size (its post chain's
    output size) stays within MAX_EDGE, whatever the number of frames."""
    from pixelview.sprites.atlas_rules import MAX_EDGE
    for unit in (1, 2, 4, 8):
        lay = atlas.layout((64, 64), 8, 1000, 1 << 20, unit)
        assert lay.per_page >= 2
        assert max(lay.size) * unit <= MAX_EDGE


def test_tile_origins_keep_the_dither_period_and_the_block_grid():
    lay = atlas.layout((40, 40), 8 * 2 * 4, 10, 1 << 20)     # DitherSize 2, PixelSize 4
    for slot in range(lay.per_page):
        x, y = lay.origin(slot)
        assert x % 64 == 0 and y % 64 == 0
    assert lay.pitch == (64, 64)


def test_the_command_writes_the_same_files_batched_trimmed_with_buffers(tmp_path):
    """``pixelview sprites`` with --trim, --buffers, an auto palette and the formats: the
    files of --page-pixels 0 (one frame at a time) and of the default pages are the same
    bytes; a negative cap is a one-line error."""
    args = ["--style", "paper",      # the command's default style runs frame by frame
            "--directions", "2", "--size", "32", "--clips", "Walk", "--fps", "4", "--trim",
            "--buffers", "--palette", "auto", "--format", "png", "aseprite", "godot"]
    outs = []
    for pages in ("0", str(atlas.PAGE_PIXELS)):
        out = tmp_path / pages
        out.mkdir()
        r = run_cli("sprites", LUMBERJACK, "-o", out / "lj.png", "--page-pixels", pages, *args)
        assert r.returncode == 0, r.stderr
        outs.append({f.name: f.read_bytes() for f in sorted(out.iterdir())})
    assert outs[0].keys() == outs[1].keys() and "lj.hex" in outs[0]
    assert [k for k in outs[0] if outs[0][k] != outs[1][k]] == []
    r = run_cli("sprites", LUMBERJACK, "-o", tmp_path / "x.png", "--page-pixels", "-1")
    assert r.returncode != 0 and "--page-pixels" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_a_folder_on_two_jobs_is_batched_and_writes_the_frame_by_frame_bytes(tmp_path):
    """--jobs: the job unit stays a model, its frames go on pages inside the job."""
    models = tmp_path / "models"
    models.mkdir()
    for m in (LUMBERJACK, ANIMATED / "greenman" / "greenman.glb"):
        (models / m.name).symlink_to(m)
    args = ["--style", "paper", "--directions", "2", "--size", "32", "--frames", "3",
            "--palette", "pico8"]
    r0 = run_cli("sprites", models, "-o", tmp_path / "a", "--jobs", "1", "--page-pixels", "0",
                 *args)
    r1 = run_cli("sprites", models, "-o", tmp_path / "b", "--jobs", "2", *args)
    assert r0.returncode == 0 and r1.returncode == 0, r0.stderr + r1.stderr
    a = {f.name: f.read_bytes() for f in sorted((tmp_path / "a").iterdir())}
    b = {f.name: f.read_bytes() for f in sorted((tmp_path / "b").iterdir())}
    assert a.keys() == b.keys() and len(a) >= 4
    assert [k for k in a if a[k] != b[k]] == []


def test_the_viewer_export_is_batched_and_the_frame_by_frame_sheet(headless_viewer,
                                                                     tmp_path):
    from PIL import Image

    v = headless_viewer(size=(800, 600), model=str(LUMBERJACK), screenshot_dir=str(tmp_path))
    v.core.loader.wait()
    v.frame(2)
    assert v.core.model == str(LUMBERJACK)
    v.core.apply(params=v.core.params.set("sprites", directions=2, sprite_size=32,
                                          clips="Walk", fps=3.0).set("dither", palette="pico8"))
    v.frame(2)
    assert "export_sprites" in v.core.panel.rects
    x0, y0, x1, y1 = v.core.panel.rects["export_sprites"]
    v.click(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    v.frame()
    assert v.core.error is None, v.core.error
    exported = np.asarray(Image.open(v.core.last_sprites).convert("RGBA"))
    p = v.core.params
    for stage, kv in sprites.SPRITE_DEFAULTS.items():
        p = p.set(stage, **({"snap": True} if stage == "camera" else kv))
    alone = sprites.render_sheet(v.core.pipeline, p, "lj", page_pixels=0)
    assert np.array_equal(exported, alone.image)
