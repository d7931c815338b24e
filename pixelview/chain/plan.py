"""The chain plan: which stages of docs/algorithm.md run for a frame, in which order and how.

``chain_plan(params, source, keep)`` is a pure function of the parameters, of what the input
offers (``'gbuffer'``: a rendered model, with depth, normals and object IDs; ``'image'``: a
plain 2-D image), of the optional stages a caller wants to read back and of whether the GPU
has compute shaders. It touches no GPU. Its ``steps`` are typed (pixelview/chain/steps.py), each with
every choice its stage needs made: the GPU executor (pixelview/chain/executor.py) hands each step to
its pass (``run(step, ctx)``) and the float64 reference (``reference.chain.post_chain``) runs
the same steps, so the two cannot disagree about what runs; a frame carries the plan it ran
(``Frame.plan``).

Parameters that ask for something the input cannot give (geometry edges, geometry outlines or
a surface-anchored dither on a 2-D image) are refused here, with the one-line ParamError the
CLI prints.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ParamError
from ..params import ChainParams
from .steps import (Anchor, AutoPaletteStep, BlockColor, CompositeStep, DitherAnchorStep,
                    DitherStep, EdgeSource, EdgeStep, FillsStep, GBufferStep,
                    GeometryOutlineStep, Hysteresis, LightingStep, LinesStep, OutlineStep,
                    PaletteSelectStep, PixelateStep, Resolution, Source, Step, UploadStep,
                    UpscaleStep)

SOURCES = tuple(str(s) for s in Source)

#: optional stages a request may keep (read back) beyond what the parameters need
KEEPABLE = ("lit", "subpixel")


@dataclass(frozen=True)
class ChainPlan:
    """What one frame runs: the decisions of ``chain_plan`` and the typed ``steps`` built from
    them (executors only read them).

    - ``source``: gbuffer | image (what the input offers).
    - ``lighting``: full | block for a G-buffer (block = one shaded sample per block: the
      lit image *is* the block grid, ``pre_pixelated``); None for an image.
    - ``keep_lit``: write the linear radiance as a stage (the lighting's extra target).
    - ``edge_resolution``: full (Canny on screen pixels, then pixelate with the edges) or
      block (pixelate first, Canny on the block grid).
    - ``edge_source``: ``edge.source`` as given (image | geometry | both | none).
    - ``canny``: the Canny stages (gray..hysteresis) run; ``hysteresis``: how stage 6 runs;
      ``grow_passes``: its pass count where it is ``CAPPED``.
    - ``geometry_edges``: geometry edges inside the edge detector: full (full-resolution
      G-buffer), block (the block G-buffer of block lighting) or None.
    - ``keep_subpixel``: keep the sub-pixel offsets as a texture (else they may live only in
      the outline scatter); ``refine``: the eq. 8 fit is on (``edge.subpixel``).
    - ``pixelate_mode``: the block colour mode that runs (center under block lighting).
    - ``outline_image`` / ``outline_geometry``: outline blocks from the image (Canny) edges /
      from the geometry edges (``pixelate.outline`` and a source that has them).
    - ``geometry_outline``: the one-block geometry outline pass (``pixelate.geometry_outline``).
    - ``dither_anchor``: screen (no threshold texture), block, surface or world.
    - ``auto_palette``: fit a palette of ``auto_colors`` to this frame's blocks before the
      dither.
    - ``upscale``: expand the block grid to the frame (PixelSize > 1); ``upscale_on_demand``:
      only when the W x H image is asked for (a request that presents the blocks).
    - ``objects``: the per-object stages the scene's objects ask for (docs/objects.md):
      'toon' (lighting), 'dither', 'palette' (a dither per object palette and the palette
      select), 'outline' (composite); empty for an image or a scene without settings.
    - ``lines``: the line stage runs (issue 20, docs/lines.md: ``art.lines_active``, or a
      flat fill, which reads its lines and regions); ``line_draw``: the composite draws the
      lines from it; ``pixel_perfect``: its thinning runs.
    - ``hue_shift``: the ramps' hue shift (in the line stage's first pass where it runs, else
      the fills step), before an 'auto' palette's fit, which so holds the shifted colours;
      ``flat_fill``: the orphan cleanup's threshold (0 = off), the fills step before the
      dither (after the palette: its colour indices are the palette's).
    """

    source: Source
    lighting: Resolution | None
    keep_lit: bool
    edge_resolution: Resolution
    edge_source: EdgeSource
    canny: bool
    geometry_edges: Resolution | None
    keep_subpixel: bool
    pixelate_mode: BlockColor
    outline_image: bool
    outline_geometry: bool
    geometry_outline: bool
    dither_anchor: Anchor
    auto_palette: bool
    upscale: bool
    objects: frozenset = frozenset()
    upscale_on_demand: bool = False
    hysteresis: Hysteresis | None = Hysteresis.LIST
    grow_passes: int = 0
    refine: bool = True
    auto_colors: int = 8
    lines: bool = False
    line_draw: bool = False
    pixel_perfect: bool = False
    hue_shift: bool = False
    flat_fill: int = 0
    texel: int = 0
    steps: tuple[Step, ...] = field(init=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "steps", _steps(self))

    @property
    def pre_pixelated(self) -> bool:
        """The lighting shaded one sample per block: its image is already the block grid."""
        return self.lighting == Resolution.BLOCK

    @property
    def block_edges(self) -> bool:
        return self.edge_resolution == Resolution.BLOCK

    @property
    def maskable_edges(self) -> bool:
        """A model's edges at full resolution (Canny on its lighting, geometry edges on its
        G-buffer): every background pixel has one constant greyscale and no geometry edge, so
        the edge stages (and the lighting) may shade only the tiles near covered pixels
        (``passes/coverage.py``, docs/performance.md "Only used work")."""
        return self.source == Source.GBUFFER and not self.block_edges and \
            (self.canny or self.geometry_edges == Resolution.FULL)

    @property
    def outline(self) -> bool:
        """Any outline blocks from the edges of ``edge.source``."""
        return self.outline_image or self.outline_geometry

    def step(self, kind: type) -> Step | None:
        """The step of type ``kind`` in this plan, or None."""
        return next((s for s in self.steps if isinstance(s, kind)), None)

    def __str__(self) -> str:
        return " -> ".join(str(s) for s in self.steps)


def _edge_step(p: ChainPlan) -> EdgeStep:
    """The edge detector's step: which edges, which hysteresis and which sub-pixel work."""
    block = p.block_edges
    geometry = p.geometry_edges == (Resolution.BLOCK if block else Resolution.FULL)
    grow = p.canny and p.hysteresis != Hysteresis.LIST
    scatter = p.outline_image and not block        # image outlines from screen pixels
    codes = grow and scatter                       # the growth path: outline codes
    keep = p.keep_subpixel and not block
    # the compute path writes its offsets itself (when kept); the growth path runs eq. 8 for
    # the outline codes, for kept offsets, or because its edges are refined
    subpixel_pass = p.canny and grow and (p.refine or keep or codes)
    return EdgeStep(resolution=p.edge_resolution, canny=p.canny, geometry=geometry,
                    hysteresis=p.hysteresis if p.canny else None,
                    grow_passes=p.grow_passes if p.canny and
                    p.hysteresis == Hysteresis.CAPPED else 0,
                    subpixel_pass=subpixel_pass, refine=p.refine, keep_subpixel=keep,
                    scatter_outline=scatter and not grow, outline_codes=codes,
                    block_gray=block and not p.pre_pixelated,
                    maskable=p.maskable_edges)


def _steps(p: ChainPlan) -> tuple[Step, ...]:
    """The stages in the order they run, each with its choices made."""
    s: list[Step] = []
    if p.source == Source.GBUFFER:
        s += [GBufferStep(p.lighting, model_anchor=p.dither_anchor == Anchor.SURFACE,
                          texel=p.texel),
              LightingStep(p.lighting, keep_lit=p.keep_lit, toon="toon" in p.objects,
                           maskable=p.maskable_edges)]
    else:
        s.append(UploadStep())
    edges = _edge_step(p)
    # edge-aware block colours need edges: without them (found after the blocks, or none
    # found at all) they are the average
    mode = p.pixelate_mode
    if mode == BlockColor.EDGE_AWARE and (p.block_edges or not (edges.canny or edges.geometry)):
        mode = BlockColor.AVERAGE
    # surface texels: the chain runs per pixel, where every block rule is the pixel itself
    pixelate = PixelateStep(mode, lit=p.pre_pixelated or (p.texel > 0 and not p.upscale))
    s += [pixelate, edges] if p.block_edges else [edges, pixelate]
    if p.outline:
        s.append(OutlineStep(p.edge_resolution, image=p.outline_image,
                             geometry=p.outline_geometry,
                             geometry_full=p.block_edges and p.outline_geometry and
                             not p.pre_pixelated,
                             codes=edges.outline_codes, edges=edges.canny or edges.geometry))
    # a G-buffer of one sample per block (block lighting) that is not the frame's pixels
    block_gbuffer = p.pre_pixelated and p.upscale
    if p.geometry_outline:
        s.append(GeometryOutlineStep(block_gbuffer=block_gbuffer))
    # the hue shift before an 'auto' palette (fitted to the shifted colours), in the line
    # stage's first pass where it runs; the flat fill's indices there too unless an 'auto'
    # palette, fitted after it, gives them (docs/lines.md)
    if p.lines:
        gbuffer = p.source == Source.GBUFFER
        s.append(LinesStep(perfect=p.pixel_perfect, ids=gbuffer,
                           block_ids=gbuffer and p.pre_pixelated,
                           objects=bool({"lines", "outline"} & p.objects), hue=p.hue_shift,
                           index=p.flat_fill > 0 and not p.auto_palette))
    elif p.hue_shift:
        s.append(FillsStep(hue=True))
    if p.dither_anchor != Anchor.SCREEN:
        s.append(DitherAnchorStep(p.dither_anchor, block_gbuffer=block_gbuffer))
    if p.auto_palette:
        s.append(AutoPaletteStep(p.auto_colors))
    if p.flat_fill:             # the flat fill needs the line stage (ChainPlan.lines)
        s.append(FillsStep(flat=p.flat_fill, index=p.auto_palette))
    object_dither = "dither" in p.objects
    s.append(DitherStep(object_dither=object_dither, object_palettes="palette" in p.objects))
    if "palette" in p.objects:
        s.append(PaletteSelectStep(object_dither=object_dither))
    s.append(CompositeStep(objects="outline" in p.objects, final=not p.upscale,
                           lines=p.line_draw))
    if p.upscale:
        s.append(UpscaleStep(on_demand=p.upscale_on_demand))
    return tuple(s)


OBJECT_STAGES = ("toon", "dither", "palette", "outline", "lines")


def chain_plan(params: ChainParams, source: str = "gbuffer",
               keep: frozenset | tuple = (), objects: frozenset | tuple = (),
               compute: bool = True, present: str = "gpu", texel: int = 0) -> ChainPlan:
    """The plan of one frame of ``params`` on an input that offers ``source``; ``keep``: the
    optional stages (``KEEPABLE``) to read back; ``objects``: the per-object stages the scene's
    settings ask for (``passes.objects.features``; an image has no objects); ``compute``: the
    GPU has compute shaders (``GPU.compute``: exact hysteresis over a candidate list);
    ``present``: the request's (``RenderRequest.present``: 'blocks' draws the upscale on
    demand); ``texel``: the surface texels' size in pixels (``texels.surface_grid``:
    ``params`` are then its per-pixel ones; 0 = the screen grid)."""
    if source not in SOURCES:
        raise ValueError(f"plan source must be one of {SOURCES}, not {source!r}")
    ep, pp, dp = params.edge, params.pixelate, params.dither
    gbuffer = source == Source.GBUFFER
    src = EdgeSource(ep.source)
    if not gbuffer:
        if src in (EdgeSource.GEOMETRY, EdgeSource.BOTH):
            raise ParamError("edge source 'geometry' needs a 3-D model: a 2-D image has no "
                             "depth or normals (use --edges image)")
        if pp.geometry_outline:
            raise ParamError("geometry outlines need a 3-D model: a 2-D image has no depth "
                             "or normals")
        if pp.grid == "surface":
            raise ParamError("pixel grid 'surface' needs a 3-D model: a 2-D image has no "
                             "surfaces (use --pixel-grid screen)")
        if dp.anchor in (Anchor.SURFACE, Anchor.WORLD):
            raise ParamError(f"dither anchor '{dp.anchor}' needs a 3-D model: a 2-D image has "
                             "no surfaces (use --dither-anchor screen)")
    lighting = Resolution(params.lighting.resolution) if gbuffer else None
    pre_pixelated = lighting == Resolution.BLOCK
    block = pre_pixelated or ep.resolution == Resolution.BLOCK
    wants_image = src in (EdgeSource.IMAGE, EdgeSource.BOTH)
    wants_geometry = src in (EdgeSource.GEOMETRY, EdgeSource.BOTH) and gbuffer
    if block:
        geometry_edges = Resolution.BLOCK if pre_pixelated and wants_geometry else None
    else:
        geometry_edges = Resolution.FULL if wants_geometry else None
    if ep.hysteresis_passes > 0:
        hysteresis = Hysteresis.CAPPED
    else:
        hysteresis = Hysteresis.LIST if compute else Hysteresis.GROW
    anchor = Anchor(dp.anchor)
    object_lines = gbuffer and "lines" in objects
    return ChainPlan(
        source=Source(source),
        lighting=lighting,
        keep_lit=gbuffer and "lit" in keep,
        edge_resolution=Resolution.BLOCK if block else Resolution.FULL,
        edge_source=src,
        canny=wants_image,
        geometry_edges=geometry_edges,
        keep_subpixel="subpixel" in keep and not block,
        pixelate_mode=BlockColor.CENTER if pre_pixelated else BlockColor(pp.mode),
        outline_image=pp.outline and wants_image,
        outline_geometry=pp.outline and wants_geometry,
        geometry_outline=pp.geometry_outline,
        # a 'block' anchor needs the camera's lattice: an image has none (screen it is)
        dither_anchor=anchor if gbuffer or anchor != Anchor.BLOCK else Anchor.SCREEN,
        auto_palette=dp.palette == "auto",
        upscale=pp.pixel_size > 1,
        upscale_on_demand=present == "blocks",
        objects=frozenset(o for o in objects if o in OBJECT_STAGES) if gbuffer
        else frozenset(),
        hysteresis=hysteresis,
        grow_passes=int(ep.hysteresis_passes) if hysteresis == Hysteresis.CAPPED else 0,
        refine=ep.subpixel,
        auto_colors=dp.auto_colors,
        lines=params.art.lines_active or params.art.flat_fill > 0 or object_lines,
        line_draw=params.art.lines_active or object_lines,
        pixel_perfect=params.art.pixel_perfect,
        hue_shift=params.art.hue_shift > 0.0,
        flat_fill=params.art.flat_fill,
        texel=texel if gbuffer else 0,
    )
