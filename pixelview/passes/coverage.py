"""Only used work (issue 13): the part of a frame where the full-screen edge stages can differ
from their value on the background, as tiles that those stages shade instead of the whole
target (docs/performance.md, "Only used work").

The lighting shades only covered pixels (G-buffer depth < 1); every other pixel keeps the
background's clear values, so its greyscale is one constant ``g``. A Gaussian blur of radius R
is the constant ``blur(g)`` wherever its window holds no covered pixel, the Sobel gradients are
exactly 0 wherever the 3 x 3 window of blurred values is constant, and non-maximum suppression
keeps nothing where the magnitude is 0. So outside the covered pixels dilated by R + 1 (in the
Chebyshev distance) the blur, Sobel and NMS outputs are known without running them: the passes
clear their targets to those values and shade only the ``Region``'s tiles. The lighting draws
the same spans (a superset of the covered pixels, depth-tested as before).

``CoverageTiles.region`` marks the TILE x TILE tiles holding a covered pixel (one pass with a
fragment per tile over the depth buffer), then takes per row of tiles the span from the first
to the last tile within ceil(radius / TILE) tiles of a covered one (a superset of the dilated
coverage: shading more pixels is still exact). Nothing is read back: a masked pass draws six
vertices per row of tiles (``shaders/common/spans.vert``) and rows with no span collapse to a
point, so the GPU never waits on the CPU in the middle of the chain. (One rectangle per tile
instead, six vertices a tile, measured slower at 1280 x 720: the vertex work ate the saving.)
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..color import blocks_along
from .base import TILE, Pass, Target


@dataclass(frozen=True)
class Region:
    """The tile spans a masked pass shades: ``spans`` (RG32F, one texel a row of TILE x TILE
    tiles of a target of ``size``: the first and one past the last tile to shade);
    ``outside``: the greyscale of every pixel outside the coverage (the background's)."""

    spans: moderngl.Texture
    size: tuple[int, int]
    outside: float

    @property
    def vertices(self) -> int:
        """The vertices of a masked draw: six a row of tiles."""
        return 6 * self.spans.height


class CoverageTiles(Pass):
    """The covered tiles of a G-buffer's depth and the spans of tiles to shade."""

    name = "coverage"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.covered = Target(self.res, 1, "f1")
        self.spans = Target(self.res, 2, "f4")

    def region(self, depth: moderngl.Texture, radius: int, outside: float) -> Region:
        """The spans holding every pixel within ``radius`` (Chebyshev) of a covered one."""
        w, h = depth.size
        grid = (blocks_along(w, TILE), blocks_along(h, TILE))
        covered = self.covered.ensure(grid)
        self.spans.ensure((1, grid[1]))
        depth.compare_func = ""        # read depth values, not comparisons
        self.fullscreen("coverage_tiles.frag", {"TILE": TILE}).draw(
            self.covered.fbo, {"u_depth": depth})
        self.fullscreen("coverage_rows.frag", {"DILATE": -(-int(radius) // TILE)}).draw(
            self.spans.fbo, {"u_tiles": covered})
        return Region(self.spans.texture, (w, h), float(outside))
