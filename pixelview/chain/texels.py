"""``pixelate.grid = 'surface'``: blocks as texels on the surfaces (docs/algorithm.md, "Surface
texels"; docs/stability.md, "The continuous orbit").

A screen block grid resamples the surfaces at a new phase whenever a surface moves by a
fraction of a block, which no block colour rule can hide (docs/stability.md). In this mode the
blocks are squares on the surfaces instead: the G-buffer takes every pixel's surface
attributes at the centre of its texel (``gbuffer.frag``, ``TEXEL_SNAP``: the square cell of
the surface dither anchor's rule, one block at the target depth, on the model anchor's
dominant-axis plane), so all pixels of a texel light alike; the rest of the chain runs per
pixel (block size 1) with the surface dither anchor on the same cells (one entry a texel,
DitherSize texels a dither cell, whatever ``dither.anchor`` says) and outlines
``outline_width`` blocks wide (both within the schema's bounds), found on the geometry
(``edge.source`` 'image' and 'both' become 'geometry': Canny on an image of texels finds the
texel borders, and outlines every textured surface). A pixel then
shows the colour of the surface point it shows, whatever the camera: the image follows the
body under an orbit or an animation, at the price of texels that are no longer screen-aligned
squares (they are seen in perspective, like a texture drawn with nearest filtering).
"""

from __future__ import annotations

import math
from dataclasses import fields

from ..params import ChainParams


def _capped(section, name: str, value: int) -> int:
    """``value`` within the schema's upper bound of ``section.name``."""
    hi = next(f.metadata.get("hi") for f in fields(section) if f.name == name)
    return int(min(value, hi)) if hi is not None else int(value)


def surface_grid(params: ChainParams) -> tuple[ChainParams, int]:
    """The per-pixel parameters the chain runs with, and the texel size in pixels (0: the
    screen grid, ``params`` as they are)."""
    pp, dp = params.pixelate, params.dither
    if pp.grid != "surface":
        return params, 0
    P = pp.pixel_size
    run = params.set("pixelate", pixel_size=1,
                     outline_width=_capped(pp, "outline_width", pp.outline_width * P))
    if run.edge.source != "none":
        run = run.set("edge", source="geometry")
    return run.set("dither", anchor="surface",
                   dither_size=_capped(dp, "dither_size", dp.dither_size * P)), P


def texel_cell(camera, texel: int) -> float:
    """The world size of a surface texel of ``texel`` pixels: the surface anchor's cell at any
    depth in orthographic, ``radius 2^ceil(log2(texel s / radius))`` with ``s`` one pixel's
    world size at the target depth (``camera.block_world`` of the per-pixel camera). The
    float64 reference has its own (``reference.stable.texel_cell``)."""
    r = camera.scene_radius
    return r * 2.0 ** math.ceil(math.log2(texel * camera.block_world / r))
