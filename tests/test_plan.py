"""The chain plan alone (pixelview/chain/plan.py), no GPU: every combination of input, edge source,
edge and lighting resolution, palette mode and PixelSize gives the stages docs/architecture.md
describes, in order; what an image cannot give is refused."""

from __future__ import annotations

import itertools

import pytest

from pixelview.errors import ParamError
from pixelview.params import ChainParams
from pixelview.chain.plan import KEEPABLE, chain_plan
from pixelview.chain.request import RenderRequest

SOURCES = ("image", "geometry", "both", "none")
RESOLUTIONS = ("full", "block")
PALETTES = ("", "pico8", "auto")
COMBOS = list(itertools.product(("gbuffer", "image"), SOURCES, RESOLUTIONS, RESOLUTIONS,
                                PALETTES, (1, 4), (True, False)))


def params_of(source, edge_res, light_res, palette, P, outline) -> ChainParams:
    return (ChainParams().set("edge", source=source, resolution=edge_res)
            .set("lighting", resolution=light_res).set("dither", palette=palette)
            .set("pixelate", pixel_size=P, outline=outline))


def names(plan):
    return [s.name for s in plan.steps]


@pytest.mark.parametrize("inp,source,edge_res,light_res,palette,P,outline", COMBOS)
def test_every_combination(inp, source, edge_res, light_res, palette, P, outline):
    p = params_of(source, edge_res, light_res, palette, P, outline)
    if inp == "image" and source in ("geometry", "both"):
        with pytest.raises(ParamError, match="needs a 3-D model"):
            chain_plan(p, inp)
        return
    plan = chain_plan(p, inp, frozenset(KEEPABLE))
    steps = names(plan)
    # the input: a G-buffer is rasterised and lit; an image is uploaded
    assert steps[:2] == (["gbuffer", "lighting"] if inp == "gbuffer" else ["upload", "edges"]
                         if edge_res == "full" else ["upload", "pixelate"])
    block_light = inp == "gbuffer" and light_res == "block"
    assert plan.lighting == (light_res if inp == "gbuffer" else None)
    assert plan.pre_pixelated == block_light
    # block lighting implies edges on the block grid; pixelation then comes before the edges
    block = block_light or edge_res == "block"
    assert plan.edge_resolution == ("block" if block else "full")
    assert (steps.index("pixelate") < steps.index("edges")) == block
    assert plan.pixelate_mode == ("center" if block_light else p.pixelate.mode)
    # which edges the detector finds
    assert plan.canny == (source in ("image", "both"))
    geometry = source in ("geometry", "both") and inp == "gbuffer"
    assert plan.geometry_edges == (None if not geometry else "full" if not block
                                   else "block" if block_light else None)
    # outlines: from the edges of the source that has them, only with pixelate.outline
    assert plan.outline == (outline and source != "none")
    assert plan.outline_geometry == (outline and geometry)
    assert ("outline" in steps) == plan.outline
    # the palette: 'auto' is fitted to the frame's blocks right before the dither
    assert plan.auto_palette == (palette == "auto")
    if palette == "auto":
        assert steps[steps.index("dither") - 1] == "auto_palette"
    else:
        assert "auto_palette" not in steps
    # the end: dither, composite, and the upscale only when blocks are bigger than a pixel
    assert steps[-3 if P > 1 else -2:] == ["dither", "composite"] + (["upscale"] if P > 1
                                                                     else [])
    # what a caller keeps: the radiance exists only behind a lighting; offsets only at full res
    assert plan.keep_lit == (inp == "gbuffer")
    assert plan.keep_subpixel == (not block)
    assert not chain_plan(p, inp).keep_lit and not chain_plan(p, inp).keep_subpixel
    assert len(set(steps)) == len(steps)
    assert chain_plan(p, inp, frozenset(KEEPABLE)) == plan        # pure: same input, same plan


def test_the_paper_path():
    plan = chain_plan(ChainParams())
    assert str(plan) == ("gbuffer:full -> lighting:full -> edges:full:canny -> pixelate:center "
                         "-> outline:image -> dither -> composite -> upscale")


def test_the_fast_path_with_both_sources():
    p = ChainParams().set("lighting", resolution="block").set("edge", source="both")
    assert str(chain_plan(p)) == ("gbuffer:block -> lighting:block -> pixelate:lit -> "
                                  "edges:block:canny+geometry -> outline:image+geometry -> "
                                  "dither -> composite -> upscale")


def test_block_edges_of_a_full_gbuffer_take_geometry_outlines_from_full_resolution():
    p = ChainParams().set("edge", source="both", resolution="block")
    plan = chain_plan(p)
    assert plan.geometry_edges is None and plan.outline_geometry and plan.canny
    assert str(plan).split(" -> ")[2:5] == ["pixelate:center", "edges:block:canny",
                                            "outline:image+geometry"]


def test_optional_stages():
    p = (ChainParams().set("pixelate", geometry_outline=True, pixel_size=1)
         .set("dither", anchor="surface"))
    assert names(chain_plan(p))[-5:] == ["outline", "geometry_outline", "dither_anchor",
                                         "dither", "composite"]
    for bad in (p.set("dither", anchor="screen"), p.set("pixelate", geometry_outline=False)):
        with pytest.raises(ParamError, match="3-D model"):
            chain_plan(bad, "image")
    # a block anchor needs the camera's lattice: an image is dithered on the screen grid
    assert chain_plan(ChainParams().set("dither", anchor="block"), "image").dither_anchor == \
        "screen"
    assert chain_plan(ChainParams().set("dither", anchor="block")).dither_anchor == "block"


def test_requests_are_immutable_and_checked():
    r = RenderRequest.everything(timing=True)
    assert r.keep == frozenset(KEEPABLE) and r.timing
    with pytest.raises(Exception):
        r.timing = False                        # frozen
    with pytest.raises(ValueError, match="unknown stages to keep"):
        RenderRequest(keep={"lti"})
    with pytest.raises(ValueError, match="framing"):
        RenderRequest(framing="spher")
    with pytest.raises(ValueError, match="plan source"):
        chain_plan(ChainParams(), "photo")
