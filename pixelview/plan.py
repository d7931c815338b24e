"""The chain plan: which stages of docs/algorithm.md run for a frame, in which order and how.

``chain_plan(params, source, keep)`` is a pure function of the parameters, of what the input
offers (``'gbuffer'``: a rendered model, with depth, normals and object IDs; ``'image'``: a
plain 2-D image) and of the optional stages a caller wants to read back. It touches no GPU.
``Pipeline`` (pixelview/pipeline.py) executes a plan on the GPU and the float64 reference
(``reference.chain.post_chain``) executes the same plan object, so the two cannot disagree
about what runs; a frame carries the plan it ran (``Frame.plan``).

Parameters that ask for something the input cannot give (geometry edges, geometry outlines or
a surface-anchored dither on a 2-D image) are refused here, with the one-line ParamError the
CLI prints.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ParamError
from .params import ChainParams

SOURCES = ("gbuffer", "image")

#: optional stages a request may keep (read back) beyond what the parameters need
KEEPABLE = ("lit", "subpixel")


@dataclass(frozen=True)
class Step:
    """One stage of the plan: its name and its mode (``''`` where it has only one)."""

    name: str
    mode: str = ""

    def __str__(self) -> str:
        return f"{self.name}:{self.mode}" if self.mode else self.name


@dataclass(frozen=True)
class ChainPlan:
    """What one frame runs. Every field is decided by ``chain_plan``; executors only read it.

    - ``source``: 'gbuffer' | 'image' (what the input offers).
    - ``lighting``: 'full' | 'block' for a G-buffer ('block' = one shaded sample per block: the
      lit image *is* the block grid, ``pre_pixelated``); None for an image.
    - ``keep_lit``: write the linear radiance as a stage (the lighting's extra target).
    - ``edge_resolution``: 'full' (Canny on screen pixels, then pixelate with the edges) or
      'block' (pixelate first, Canny on the block grid).
    - ``edge_source``: ``edge.source`` as given (image | geometry | both | none).
    - ``canny``: the Canny stages (gray..hysteresis) run.
    - ``geometry_edges``: geometry edges inside the edge detector: 'full' (full-resolution
      G-buffer), 'block' (the block G-buffer of block lighting) or None.
    - ``keep_subpixel``: keep the sub-pixel offsets as a texture (else they may live only in
      the outline scatter).
    - ``pixelate_mode``: the block colour mode that runs ('center' under block lighting).
    - ``outline_image`` / ``outline_geometry``: outline blocks from the image (Canny) edges /
      from the geometry edges (``pixelate.outline`` and a source that has them).
    - ``geometry_outline``: the one-block geometry outline pass (``pixelate.geometry_outline``).
    - ``dither_anchor``: 'screen' (no threshold texture), 'block' or 'surface'.
    - ``auto_palette``: fit a palette to this frame's blocks before the dither.
    - ``upscale``: expand the block grid to the frame (PixelSize > 1).
    - ``objects``: the per-object stages the scene's objects ask for (docs/objects.md):
      'toon' (lighting), 'dither', 'palette' (a dither per object palette and the palette
      select), 'outline' (composite); empty for an image or a scene without settings.
    - ``lines``: the line stage's state runs (issue 20, docs/lines.md: ``art.lines_active`` or a
      flat fill, which reads its lines and regions); ``line_draw``: the composite draws the
      lines from it; ``pixel_perfect``: its thinning runs.
    - ``hue_shift`` / ``flat_fill``: the ramps' hue shift and the orphan cleanup, before the
      dither.
    """

    source: str
    lighting: str | None
    keep_lit: bool
    edge_resolution: str
    edge_source: str
    canny: bool
    geometry_edges: str | None
    keep_subpixel: bool
    pixelate_mode: str
    outline_image: bool
    outline_geometry: bool
    geometry_outline: bool
    dither_anchor: str
    auto_palette: bool
    upscale: bool
    objects: frozenset = frozenset()
    lines: bool = False
    line_draw: bool = False
    pixel_perfect: bool = False
    hue_shift: bool = False
    flat_fill: bool = False

    @property
    def pre_pixelated(self) -> bool:
        """The lighting shaded one sample per block: its image is already the block grid."""
        return self.lighting == "block"

    @property
    def block_edges(self) -> bool:
        return self.edge_resolution == "block"

    @property
    def maskable_edges(self) -> bool:
        """A model's edges at full resolution (Canny on its lighting, geometry edges on its
        G-buffer): every background pixel has one constant greyscale and no geometry edge, so
        the edge stages (and the lighting) may shade only the tiles near covered pixels
        (``passes/coverage.py``, docs/performance.md "Only used work")."""
        return self.source == "gbuffer" and not self.block_edges and \
            (self.canny or self.geometry_edges == "full")

    @property
    def outline(self) -> bool:
        """Any outline blocks from the edges of ``edge.source``."""
        return self.outline_image or self.outline_geometry

    @property
    def steps(self) -> tuple[Step, ...]:
        """The stages in the order they run, with their modes."""
        s: list[Step] = []
        if self.source == "gbuffer":
            light = self.lighting + (":objects" if "toon" in self.objects else "")
            s += [Step("gbuffer", self.lighting), Step("lighting", light)]
        else:
            s.append(Step("upload"))
        edge_mode = "+".join(m for m, on in (("canny", self.canny),
                                             ("geometry", self.geometry_edges)) if on) or "none"
        edges = Step("edges", f"{self.edge_resolution}:{edge_mode}")
        pixelate = Step("pixelate", "lit" if self.pre_pixelated else self.pixelate_mode)
        if self.block_edges:
            s += [pixelate, edges]
        else:
            s += [edges, pixelate]
        if self.outline:
            parts = [m for m, on in (("image", self.outline_image),
                                     ("geometry", self.outline_geometry)) if on]
            s.append(Step("outline", "+".join(parts)))
        if self.geometry_outline:
            s.append(Step("geometry_outline"))
        if self.lines:
            s.append(Step("lines", "perfect" if self.pixel_perfect else ""))
        if self.dither_anchor != "screen":
            s.append(Step("dither_anchor", self.dither_anchor))
        if self.hue_shift:
            s.append(Step("hue_shift"))
        if self.auto_palette:
            s.append(Step("auto_palette"))
        if self.flat_fill:
            s.append(Step("flat_fill"))
        s.append(Step("dither", "objects" if {"dither", "palette"} & self.objects else ""))
        if "palette" in self.objects:
            s.append(Step("palette_select"))
        s.append(Step("composite", "lines" if self.line_draw else
                      "objects" if "outline" in self.objects else ""))
        if self.upscale:
            s.append(Step("upscale"))
        return tuple(s)

    def __str__(self) -> str:
        return " -> ".join(str(s) for s in self.steps)


OBJECT_STAGES = ("toon", "dither", "palette", "outline")


def chain_plan(params: ChainParams, source: str = "gbuffer",
               keep: frozenset | tuple = (), objects: frozenset | tuple = ()) -> ChainPlan:
    """The plan of one frame of ``params`` on an input that offers ``source``; ``keep``: the
    optional stages (``KEEPABLE``) to read back; ``objects``: the per-object stages the scene's
    settings ask for (``passes.objects.features``; an image has no objects)."""
    if source not in SOURCES:
        raise ValueError(f"plan source must be one of {SOURCES}, not {source!r}")
    ep, pp, dp = params.edge, params.pixelate, params.dither
    gbuffer = source == "gbuffer"
    src = ep.source
    if not gbuffer:
        if src in ("geometry", "both"):
            raise ParamError("edge source 'geometry' needs a 3-D model: a 2-D image has no "
                             "depth or normals (use --edges image)")
        if pp.geometry_outline:
            raise ParamError("geometry outlines need a 3-D model: a 2-D image has no depth "
                             "or normals")
        if dp.anchor == "surface":
            raise ParamError("dither anchor 'surface' needs a 3-D model: a 2-D image has "
                             "no surfaces (use --dither-anchor screen)")
    lighting = params.lighting.resolution if gbuffer else None
    pre_pixelated = lighting == "block"
    block = pre_pixelated or ep.resolution == "block"
    wants_image = src in ("image", "both")
    wants_geometry = src in ("geometry", "both") and gbuffer
    if block:
        geometry_edges = "block" if pre_pixelated and wants_geometry else None
    else:
        geometry_edges = "full" if wants_geometry else None
    return ChainPlan(
        source=source,
        lighting=lighting,
        keep_lit=gbuffer and "lit" in keep,
        edge_resolution="block" if block else "full",
        edge_source=src,
        canny=wants_image,
        geometry_edges=geometry_edges,
        keep_subpixel="subpixel" in keep and not block,
        pixelate_mode="center" if pre_pixelated else pp.mode,
        outline_image=pp.outline and wants_image,
        outline_geometry=pp.outline and wants_geometry,
        geometry_outline=pp.geometry_outline,
        # a 'block' anchor needs the camera's lattice: an image has none (screen it is)
        dither_anchor=dp.anchor if gbuffer or dp.anchor != "block" else "screen",
        auto_palette=dp.palette == "auto",
        upscale=pp.pixel_size > 1,
        objects=frozenset(o for o in objects if o in OBJECT_STAGES) if gbuffer
        else frozenset(),
        lines=params.art.lines_active or params.art.flat_fill > 0,
        line_draw=params.art.lines_active,
        pixel_perfect=params.art.pixel_perfect,
        hue_shift=params.art.hue_shift > 0.0,
        flat_fill=params.art.flat_fill > 0,
    )
