"""Per-object settings on the GPU (issue 12; docs/objects.md): the object table.

``ObjectTable.update(scene, params)`` resolves every draw item's settings (the model file's
``DrawItem.settings``, then ``ChainParams.objects`` by item name) and uploads them as a small
RGBA32F texture indexed by the object id the G-buffer writes (``shaders/common/objects.glsl``).
``features`` says which stages need it; with every object at its defaults it is empty and no
shader compiles the per-object code, so the chain runs exactly as without the feature.
"""

from __future__ import annotations

import numpy as np

from ..params import ChainParams
from ..params_objects import ObjectParams
from ..scene.objects import effective
from ..chain.steps import PaletteSelectStep
from .base import Pass, Target
from .dither import Ditherer

MAX_OBJECTS = 16383     # the table's width (texture width limit 16384, id 0 = background)


def object_palettes(settings: list[ObjectParams], chain_palette: str) -> list[str]:
    """The distinct object palettes that differ from the chain's, in order of first use."""
    out: list[str] = []
    for s in settings:
        if s.palette and s.palette != chain_palette and s.palette not in out:
            out.append(s.palette)
    return out


def table_rows(settings: list[ObjectParams], palettes=()) -> np.ndarray:
    """3 x (n + 1) x 4 float32: the table of docs/objects.md for objects 1..n (row 0 = the
    background, all as the chain); ``palettes``: ``object_palettes``."""
    n = len(settings)
    t = np.zeros((3, n + 1, 4), np.float32)
    t[0, :, 0] = -1.0
    t[0, :, 1:4] = 1.0
    t[2, :, 1:3] = 1.0          # outer, inner lines on (issue 20, docs/lines.md)
    for i, s in enumerate(settings, start=1):
        t[0, i] = (s.toon_bands, float(s.outline), float(s.edges), float(s.dither))
        if s.outline_color:
            t[1, i, :3] = s.outline_color
            t[1, i, 3] = 1.0
        if s.palette in palettes:
            t[2, i, 0] = palettes.index(s.palette) + 1
        t[2, i, 1:3] = (float(s.outer_lines), float(s.inner_lines))
    return t


def features(settings: list[ObjectParams], chain_palette: str = "") -> frozenset:
    """Which per-object stages run: 'toon' (lighting), 'dither', 'palette' (dither and the
    palette select), 'outline' (composite), 'lines' (the line stage's classes, docs/lines.md)."""
    f = set()
    if object_palettes(settings, chain_palette):
        f.add("palette")
    for s in settings:
        if s.toon_bands != -1:
            f.add("toon")
        if not s.dither:
            f.add("dither")
        if not s.outline or not s.edges or s.outline_color:
            f.add("outline")
        if not s.outer_lines or not s.inner_lines:
            f.add("lines")
    return frozenset(f)


def resolve(scene, params: ChainParams) -> list[ObjectParams]:
    """The effective settings of the scene's items, in object-id order (ids 1..n)."""
    if scene is None:
        return []
    over = dict(params.objects)
    items = sorted(scene.items, key=lambda it: it.object_id)
    return [effective(it, over.get(it.name)) for it in items[:MAX_OBJECTS]]


class ObjectBinding:
    """What a shader including ``common/objects.glsl`` reads: the table, the id buffer, and
    the id buffer's pixels per block (PixelSize at full resolution, 1 for a block G-buffer)."""

    def __init__(self, table, ids, ids_P: int, features: frozenset) -> None:
        self.table, self.ids, self.ids_P, self.features = table, ids, int(ids_P), features

    def bind(self, textures: dict, uniforms: dict) -> None:
        textures["u_objects"] = self.table
        textures["u_ids"] = self.ids
        uniforms["u_ids_P"] = self.ids_P


class ObjectTable(Pass):
    name = "objects"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.texture = None
        self._data = None
        self.features: frozenset = frozenset()
        self.palettes: list[str] = []

    def update(self, scene, params: ChainParams) -> frozenset:
        settings = resolve(scene, params)
        self.features = features(settings, params.dither.palette)
        if not self.features:
            return self.features
        self.palettes = object_palettes(settings, params.dither.palette)
        t = table_rows(settings, self.palettes)
        raw = t.tobytes()
        size = (t.shape[1], 3)
        if self.texture is None or self.texture.size != size:
            if self.texture is not None:
                self.res.release(self.texture)
            self.texture = self.res.texture(size, 4, "f4")
            self._data = None
        if raw != self._data:
            self.texture.write(raw)
            self._data = raw
        return self.features


class PaletteSelectPass(Pass):
    """Per-object palettes: the chain's dither with each object palette's blocks taken from the
    dither with that palette (``palette_select.frag``); two targets used in turn."""

    name = "palette_select"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.targets = [Target(self.res, 4, "f1"), Target(self.res, 4, "f1")]
        self._turn = 0
        self.dithers: list[Ditherer] = []    # one per object palette in use

    def run(self, step: PaletteSelectStep, ctx) -> None:
        """The dither once more with each object palette (``ctx.object_palettes``), its
        objects' blocks selected into the chain's dither."""
        dp, highlight = ctx.params.dither, ctx.params.pixelate.highlight
        dithered = ctx.get("dithered")
        for k, spec in enumerate(ctx.object_palettes, start=1):
            if len(self.dithers) < k:
                self.dithers.append(Ditherer(self.gpu))
            dk = self.dithers[k - 1].draw(
                ctx.get("pixelated"), dp.replace(palette=spec),
                thresholds=ctx.get("dither_index"), edge_class=ctx.get("geometry_outline"),
                highlight=highlight, objects=ctx.objects if step.object_dither else None)
            dithered = self._select(dithered, dk, k, ctx.objects)
        ctx.keep("dithered", dithered)
        ctx.tick("dither")

    def _select(self, base, other, index: int, objects: ObjectBinding):
        out = self.targets[self._turn]
        self._turn ^= 1
        out.ensure(base.size)
        tex = {"u_base": base, "u_other": other}
        uni = {"u_index": int(index)}
        objects.bind(tex, uni)
        self.fullscreen("palette_select.frag").draw(out.fbo, tex, uni)
        return out.texture
