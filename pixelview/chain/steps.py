"""The typed steps of a chain plan (pixelview/chain/plan.py): one frozen dataclass per stage, with
every choice the stage needs already made (enums and booleans, never a string to test again).

``chain_plan`` builds them; the GPU executor (pixelview/chain/executor.py) hands each to the pass that
runs it (``run(step, ctx)``) and the float64 reference (pixelview/reference/chain.py) runs the
same steps. A step's ``label`` is what ``str(plan)`` prints (``name:mode``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar


class Source(StrEnum):
    """What the input offers: a rendered model (depth, normals, object IDs) or a 2-D image."""
    GBUFFER = "gbuffer"
    IMAGE = "image"


class Resolution(StrEnum):
    """Where a stage runs: on screen pixels or on the block grid (the fast paths)."""
    FULL = "full"
    BLOCK = "block"


class BlockColor(StrEnum):
    """The block colour rule that runs (stage 8, ``pixelate.mode``)."""
    CENTER = "center"
    AVERAGE = "average"
    EDGE_AWARE = "edge_aware"


class Anchor(StrEnum):
    """What the dither matrix is anchored to (``dither.anchor``, docs/stability.md): the
    screen's block grid, the camera's world block lattice, the model's surface (its rest pose
    where it is posed), the posed surface in world space."""
    SCREEN = "screen"
    BLOCK = "block"
    SURFACE = "surface"
    WORLD = "world"


class EdgeSource(StrEnum):
    """Which edges ``edge.source`` asks for: the image's (Canny), the G-buffer's geometry
    edges, both (their union) or none."""
    IMAGE = "image"
    GEOMETRY = "geometry"
    BOTH = "both"
    NONE = "none"


class Hysteresis(StrEnum):
    """How stage 6 runs: ``LIST`` exact, union-find over the candidate list (compute shaders,
    GL 4.3); ``GROW`` exact, 3x3 growth passes until an occlusion query counts no change
    (GL 3.3); ``CAPPED`` exactly ``edge.hysteresis_passes`` growth passes (the speed knob)."""
    LIST = "list"
    GROW = "grow"
    CAPPED = "capped"


class Step:
    """Base of the typed steps: ``name`` is the stage, ``label`` its mode ('' if it has one)."""

    name: ClassVar[str] = ""

    @property
    def label(self) -> str:
        return ""

    def __str__(self) -> str:
        return f"{self.name}:{self.label}" if self.label else self.name


def _flags(**on) -> str:
    """A step label's part: the names of the choices that are on, joined by '+'."""
    return "+".join(name for name, value in on.items() if value)


@dataclass(frozen=True)
class GBufferStep(Step):
    """Stage 1a: rasterise the scene, at full resolution or one sample per block;
    ``model_anchor``: also the model anchor (passes/model_anchor.py) where the scene is posed
    (the surface dither anchor reads it); ``texel``: the surface texels' size in pixels
    (``pixelate.grid`` 'surface', pixelview/chain/texels.py: the attributes at the texel centres and
    the model anchor on a still scene too; 0 = none)."""
    name: ClassVar[str] = "gbuffer"
    resolution: Resolution = Resolution.FULL
    model_anchor: bool = False
    texel: int = 0

    @property
    def label(self) -> str:
        return str(self.resolution)


@dataclass(frozen=True)
class LightingStep(Step):
    """Stage 1b (eq. 1-3). ``keep_lit``: also write the linear radiance; ``toon``: per-object
    toon bands; ``maskable``: only the tiles near covered pixels may be shaded (the edges that
    follow read nothing else: docs/performance.md "Only used work")."""
    name: ClassVar[str] = "lighting"
    resolution: Resolution = Resolution.FULL
    keep_lit: bool = False
    toon: bool = False
    maskable: bool = False

    @property
    def label(self) -> str:
        return str(self.resolution) + (":objects" if self.toon else "")


@dataclass(frozen=True)
class UploadStep(Step):
    """A 2-D image as the display colour and its greyscale."""
    name: ClassVar[str] = "upload"


@dataclass(frozen=True)
class EdgeStep(Step):
    """Stages 3-7b. ``resolution``: on screen pixels or on the block grid (the greyscale of the
    pixelated blocks, made here when ``block_gray``); ``canny``: the Canny stages run, their
    hysteresis as ``hysteresis``; ``geometry``: geometry edges from this resolution's
    G-buffer; ``subpixel_pass``: the eq. 8 pass runs (``refine``: with the fit, else offsets 0);
    ``keep_subpixel``: the offsets kept as a texture; ``scatter_outline``: the compute
    hysteresis scatters the outline blocks; ``outline_codes``: the sub-pixel pass writes the
    growth path's outline codes; ``maskable``: only the coverage region may be shaded;
    ``grow_passes``: the growth passes of ``CAPPED`` (``edge.hysteresis_passes``; 0 otherwise:
    ``GROW`` runs until no pixel changes)."""
    name: ClassVar[str] = "edges"
    resolution: Resolution = Resolution.FULL
    canny: bool = True
    geometry: bool = False
    hysteresis: Hysteresis | None = Hysteresis.LIST
    grow_passes: int = 0
    subpixel_pass: bool = False
    refine: bool = True
    keep_subpixel: bool = False
    scatter_outline: bool = False
    outline_codes: bool = False
    block_gray: bool = False
    maskable: bool = False

    @property
    def label(self) -> str:
        found = _flags(canny=self.canny, geometry=self.geometry) or "none"
        return f"{self.resolution}:{found}"


@dataclass(frozen=True)
class PixelateStep(Step):
    """Stage 8: block colours by ``mode`` (with the edges for 'edge_aware'); ``lit``: the block
    lighting's image already is the block grid (nothing runs)."""
    name: ClassVar[str] = "pixelate"
    mode: BlockColor = BlockColor.CENTER
    lit: bool = False

    @property
    def label(self) -> str:
        return "lit" if self.lit else str(self.mode)


@dataclass(frozen=True)
class OutlineStep(Step):
    """Outline blocks (stage 8's outline) from the image (Canny) edges and/or the geometry
    edges. At full resolution the image outline blocks are the growth path's outline codes
    made blocks (``codes``) or those the compute hysteresis scattered; on the block grid each
    edge block is an outline block (``edges``: the edge step found some); ``geometry_full``:
    the geometry edges are found at full resolution for it (block edges of a full G-buffer)."""
    name: ClassVar[str] = "outline"
    resolution: Resolution = Resolution.FULL
    image: bool = False
    geometry: bool = False
    geometry_full: bool = False
    codes: bool = False
    edges: bool = False

    @property
    def label(self) -> str:
        return _flags(image=self.image, geometry=self.geometry)


@dataclass(frozen=True)
class GeometryOutlineStep(Step):
    """The one-block geometry outline pass (``pixelate.geometry_outline``, docs/outlines.md);
    ``block_gbuffer``: the G-buffer has one sample per block (block lighting, PixelSize > 1)."""
    name: ClassVar[str] = "geometry_outline"
    block_gbuffer: bool = False


@dataclass(frozen=True)
class DitherAnchorStep(Step):
    """The per-block dither matrix entries of a block or surface anchor; ``block_gbuffer``:
    the G-buffer has one sample per block (block lighting, PixelSize > 1)."""
    name: ClassVar[str] = "dither_anchor"
    anchor: Anchor = Anchor.BLOCK
    block_gbuffer: bool = False

    @property
    def label(self) -> str:
        return str(self.anchor)


@dataclass(frozen=True)
class AutoPaletteStep(Step):
    """Fit ``colors`` palette colours to this frame's covered blocks (read back)."""
    name: ClassVar[str] = "auto_palette"
    colors: int = 8


@dataclass(frozen=True)
class DitherStep(Step):
    """Stage 9 (eq. 9-10). ``object_dither``: objects with dither off keep their colour;
    ``object_palettes``: a per-object palette select follows (label 'objects')."""
    name: ClassVar[str] = "dither"
    object_dither: bool = False
    object_palettes: bool = False

    @property
    def label(self) -> str:
        return "objects" if self.object_dither or self.object_palettes else ""


@dataclass(frozen=True)
class PaletteSelectStep(Step):
    """The dither once more per object palette, its objects' blocks selected in."""
    name: ClassVar[str] = "palette_select"
    object_dither: bool = False


@dataclass(frozen=True)
class LinesStep(Step):
    """Issue 20's line stage (docs/lines.md): the outline blocks classified outer / inner and
    kept per class, the blocks' regions; ``perfect``: the pixel-perfect thinning runs (on the
    outline blocks, where there are any); ``ids``: the G-buffer's object ids and
    depth are read (a model), ``block_ids``: one id sample per block (block lighting);
    ``objects``: objects have their own line or outline keys (the object table is read);
    ``hue``: its first pass also makes the ramps' hue shift of the block colours (what the
    steps after it read: the fills' own pass is saved); ``index``: and the flat fill's colour
    indices (the palette is known: no 'auto' palette is fitted after it)."""
    name: ClassVar[str] = "lines"
    perfect: bool = False
    ids: bool = False
    block_ids: bool = False
    objects: bool = False
    hue: bool = False
    index: bool = False

    @property
    def label(self) -> str:
        return _flags(perfect=self.perfect, hue=self.hue, index=self.index)


@dataclass(frozen=True)
class FillsStep(Step):
    """Issue 20's fills before the dither (docs/lines.md): ``hue``: the ramps' hue shift (where
    the line stage did not make it); ``flat``: the orphan cleanup on the plain quantisation's
    colour indices (blocks with fewer than ``flat`` same-index neighbours; 0 = off);
    ``index``: the indices are made here (the line stage did not make them)."""
    name: ClassVar[str] = "fills"
    hue: bool = False
    flat: int = 0
    index: bool = False

    @property
    def label(self) -> str:
        return _flags(hue=self.hue, flat=self.flat, index=self.index)


@dataclass(frozen=True)
class CompositeStep(Step):
    """Stage 10 on the block grid: outline colour, transparency. ``objects``: per-object
    outline settings; ``final``: the block grid is the frame (PixelSize 1, no upscale);
    ``lines``: the lines come from the line stage (class colours, sel-out; docs/lines.md)."""
    name: ClassVar[str] = "composite"
    objects: bool = False
    final: bool = False
    lines: bool = False

    @property
    def label(self) -> str:
        return "lines" if self.lines else "objects" if self.objects else ""


@dataclass(frozen=True)
class UpscaleStep(Step):
    """The block grid expanded to the frame (PixelSize > 1); ``on_demand``: drawn the first
    time the frame's W x H image is asked for (a request that presents the blocks)."""
    name: ClassVar[str] = "upscale"
    on_demand: bool = False
