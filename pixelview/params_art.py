"""The schema of the pixel-art stages (issue 20; docs/lines.md): one dataclass, ``ArtParams``,
registered in ``params.STAGES`` as the group ``art``. Its defaults leave the paper's chain as it
is: no stage of it runs unless a field asks for it (``active``)."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ParamError
from .param_fields import P, Params

# The stages' fixed constants, read by the GPU passes (passes/lines.py) and by their float64
# twins (reference/lines.py, reference/fills.py) alike: production code never imports the
# reference, so they live here beside the parameters.
#: the four 2 x 2 subfields (x % 2, y % 2) of one thinning round, in order
SUBFIELDS = ((0, 0), (1, 0), (0, 1), (1, 1))
#: thinning rounds (each: the four subfields). A second round would remove the corners a first
#: round's removals turn into L-corners (a T whose stem was cut); measured on the clean style's
#: sheets of lumberjack, SimpleMorph and luanti_spider it changed no pixel's L-corner share
#: (1, 2 and 3 rounds alike), so one round: four passes (docs/lines.md)
ROUNDS = 1
#: the OKLab chroma a full-weight hue shift of strength 1 adds toward its hue
HUE_CHROMA = 0.1
#: flat-fill passes: a pass cleans the orphans whose chosen neighbour stays; the next cleans
#: the ones beside another orphan that changed too (two adjacent specks)
FLAT_PASSES = 2


def _color_ok(c: tuple) -> bool:
    return len(c) in (0, 3) and all(not isinstance(x, bool) and isinstance(x, (int, float))
                                    and 0.0 <= x <= 1.0 for x in c)


@dataclass(frozen=True)
class ArtParams(Params):
    """Pixel-art stages: line topology, selective outlines, flat fills, hue-shifted ramps."""

    pixel_perfect: bool = P(False, "lines: remove each L-corner block (a line block with a line "
                            "neighbour both horizontally and vertically) and, at outline width "
                            "1, one block of each run two line blocks across, where the line "
                            "stays 8-connected and no gap opens to another region "
                            "(docs/lines.md)",
                            cli="--pixel-perfect")
    outer_lines: bool = P(True, "lines: draw the outer lines (silhouette: on the background, "
                          "against it, or against a farther object)", cli="--outer-lines")
    inner_lines: bool = P(True, "lines: draw the inner lines (creases, object-ID, texture and "
                          "Canny edges inside an object)", cli="--inner-lines")
    outer_color: tuple = P((), "colour of the outer lines (sRGB, 0..1; empty = "
                           "pixelate.outline_color)", cli="--outer-color")
    inner_color: tuple = P((), "colour of the inner lines (sRGB, 0..1; empty = "
                           "pixelate.outline_color)", cli="--inner-color")
    line_color: str = P("fixed", "line colour: 'fixed' = the class colour; 'selout' = the fill "
                        "the line borders, darkened in OKLab by selout_darken (then the nearest "
                        "palette colour when a palette is set: the darkest step of its ramp)",
                        choices=("fixed", "selout"), cli="--line-color")
    selout_darken: float = P(0.45, "sel-out: OKLab lightness of the bordering fill scaled by "
                             "1 - selout_darken", lo=0.0, hi=1.0, cli="--selout-darken",
                             step=0.01)
    flat_fill: int = P(0, "flat fills: a block with fewer than this many of its 4 neighbours "
                       "sharing its colour index takes its neighbourhood's majority colour "
                       "(0 = off, 1 = orphans only); never across an object or a line; runs "
                       "before the dither, on the plain quantisation's indices",
                       lo=0, hi=2, cli="--flat-fill")
    hue_shift: float = P(0.0, "ramps: strength of the hue shift (0 = off): blocks darker than "
                         "hue_pivot move toward shadow_hue, lighter ones toward highlight_hue, "
                         "in OKLab (1 = 0.1 OKLab chroma at full weight)", lo=0.0, hi=1.0,
                         cli="--hue-shift", step=0.01)
    shadow_hue: float = P(280.0, "ramps: OKLab hue angle (degrees) shadows shift toward",
                          lo=0.0, hi=360.0, cli="--shadow-hue")
    highlight_hue: float = P(85.0, "ramps: OKLab hue angle (degrees) highlights shift toward",
                             lo=0.0, hi=360.0, cli="--highlight-hue")
    hue_pivot: float = P(0.6, "ramps: OKLab lightness that is neither shadow nor highlight",
                         lo=0.05, hi=0.95, cli="--hue-pivot", step=0.01)

    def _check(self) -> None:
        for name in ("outer_color", "inner_color"):
            if not _color_ok(getattr(self, name)):
                raise ParamError(f"art.{name} must be three numbers in 0..1 (or empty)")

    @property
    def lines_active(self) -> bool:
        """The line stage runs (given outlines): any of its fields off its default."""
        return (self.pixel_perfect or not self.outer_lines or not self.inner_lines
                or bool(self.outer_color) or bool(self.inner_color)
                or self.line_color != "fixed")
