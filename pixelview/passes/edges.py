"""Stages 3-7b: Gaussian blur, Sobel, non-maximum suppression and double threshold, hysteresis,
sub-pixel refinement (paper 3.2; eq. 4-8), and geometry edges from the G-buffer.

``EdgeDetector.run(step, ctx)`` chains the ones its ``EdgeStep`` names over a greyscale texture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl
import numpy as np

from ..color import block_grid
from ..params import EdgeParams
from ..gpu.context import read_texture
from .base import Pass, Target, depth_test, mrt_framebuffer
from ..chain.steps import EdgeStep, Hysteresis
from .coverage import Region
from .hysteresis import HysteresisPass
from .image_input import GrayPass
from .outputs import Output, read_channel, read_edge, read_float



def float_dtype(params: EdgeParams) -> str:
    """moderngl dtype of the edge intermediates: 'f4' (fp32) or 'f2' (fp16, edge.precision)."""
    return "f2" if params.precision == "fp16" else "f4"


def gaussian_weights(size: int, sigma: float) -> np.ndarray:
    """Eq. (7) sampled at integer offsets 0..size//2 and normalised as a 1-D kernel (float64).

    The 2-D kernel of eq. (6) is the outer product of this kernel with itself.
    """
    r = size // 2
    x = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-(x * x) / (2.0 * sigma * sigma))
    g /= g.sum()
    return g[r:]


class BlurPass(Pass):
    """Eq. (6)/(7): one 2-D pass over the (2R+1)^2 window, R compiled in."""

    name = "blur"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f4")
        self.one = Target(self.res, 1, "f4")       # 1 x 1: the blur of a constant
        self.one_src = Target(self.res, 1, "f4")
        self.one_span = Target(self.res, 2, "f4")
        self._constant: dict = {}

    def _defines(self, params: EdgeParams) -> dict:
        return {"BLUR_R": params.blur_size // 2, "ROUND8": params.canny_8bit}

    def _weights(self, params: EdgeParams) -> tuple:
        return tuple(float(x) for x in gaussian_weights(params.blur_size, params.sigma))

    def constant(self, g: float, params: EdgeParams) -> float:
        """What the pass writes where its window holds only the greyscale ``g``: the masked
        program itself run on a 1 x 1 image of ``g`` (replicate border), read back once per
        value and parameters, so a region's clear value is the shaded value bit for bit."""
        dt = float_dtype(params)
        key = (np.float32(g).tobytes(), params.blur_size, params.sigma, params.canny_8bit, dt)
        src, out = self.one_src.ensure((1, 1)), self.one.ensure((1, 1), dt)
        span = self.one_span.ensure((1, 1))    # kept alive between frames (sweep_targets)
        if key not in self._constant:
            src.write(np.float32(g).tobytes())
            span.write(np.array([0.0, 1.0], np.float32).tobytes())
            self.shade("blur.frag", self._defines(params), self.one.fbo, {"u_src": src},
                       {"u_weight": self._weights(params)}, Region(span, (1, 1), g))
            if len(self._constant) > 16:
                self._constant.clear()
            self._constant[key] = float(read_texture(out).reshape(-1)[0])
        return self._constant[key]

    def render(self, gray: moderngl.Texture, params: EdgeParams,
               region: Region | None = None) -> moderngl.Texture:
        """``region``: shade only its tiles; the rest is the blur of ``region.outside``."""
        self.out.ensure(gray.size, float_dtype(params))
        if region is not None:
            self.out.fbo.clear(self.constant(region.outside, params), 0.0, 0.0, 0.0)
        self.shade("blur.frag", self._defines(params), self.out.fbo, {"u_src": gray},
                   {"u_weight": self._weights(params)}, region)
        return self.out.texture


class SobelPass(Pass):
    """Eq. (4) and (5): gradients (RG32F) and magnitude (R32F)."""

    name = "sobel"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.grad = Target(self.res, 2, "f4")
        self.magnitude = Target(self.res, 1, "f4")
        self._fbo = None

    def render(self, blur: moderngl.Texture, params: EdgeParams,
               region: Region | None = None) -> None:
        """``region``: shade only its tiles; the gradients are 0 elsewhere."""
        dt = float_dtype(params)
        self._fbo = mrt_framebuffer(self.res, self._fbo, self.grad.ensure(blur.size, dt),
                                    self.magnitude.ensure(blur.size, dt))
        if region is not None:
            self._fbo[0].clear(0.0, 0.0, 0.0, 0.0)
        self.shade("sobel.frag", None, self._fbo[0], {"u_blur": blur}, region=region)


class NMSPass(Pass):
    """Non-maximum suppression and the double threshold (OpenCV's rules)."""

    name = "nms"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.nms = Target(self.res, 1, "f4")
        self.cls = Target(self.res, 1, "f1")
        self.mask = None        # depth texture: 0 on candidate pixels, 1 elsewhere
        self._mask_used = -1
        self._fbo = None
        self._masked_fbo = None

    def _free_mask(self) -> None:
        if self._masked_fbo is not None:
            self.res.release(self._masked_fbo[0])
            self._masked_fbo = None
        if self.mask is not None:
            self.res.release(self.mask)
            self.mask = None

    def sweep(self, frame_index: int) -> None:
        """Free the candidate mask when this frame did not use it (see ``sweep_targets``)."""
        if self.mask is not None and self._mask_used < frame_index:
            self._free_mask()

    def render(self, grad: moderngl.Texture, magnitude: moderngl.Texture,
               params: EdgeParams, candidates: "CandidateList | None" = None,
               mask: bool = False, region: Region | None = None) -> None:
        """With ``candidates`` (compute path) the pass also appends every candidate pixel to
        the list that exact hysteresis runs over. With ``mask`` it also writes the candidate
        mask (``self.mask``, a depth buffer: 0 on candidates, 1 elsewhere): the growth passes
        are depth-tested against it, so only candidate pixels run them. With ``region`` only
        its tiles are shaded: elsewhere the magnitude is 0, nothing is kept (0, class 0,
        mask 1)."""
        size, dt = grad.size, float_dtype(params)
        nms, cls = self.nms.ensure(size, dt), self.cls.ensure(size)
        if mask:
            if self.mask is None or self.mask.size != size:
                self._free_mask()
                self.mask = self.res.depth_texture(size)
            self._mask_used = self.gpu.frame_index
            self._masked_fbo = mrt_framebuffer(self.res, self._masked_fbo, nms, cls,
                                               depth=self.mask)
        else:
            self._fbo = mrt_framebuffer(self.res, self._fbo, nms, cls)
        low, high = sorted((params.low, params.high))
        # OpenCV: thresholds are squared for L2 gradients (capped at 32767 first) and floored.
        low2 = math.floor(min(low, 32767.0) ** 2)
        high2 = math.floor(min(high, 32767.0) ** 2)
        if candidates is not None:
            candidates.reset(size)
        defines = {"INTEGER": params.canny_8bit, "LIST": candidates is not None,
                   "DEPTH_MASK": mask}
        tex = {"u_grad": grad, "u_magnitude": magnitude}
        uni = {"u_low": low, "u_high": high, "u_low2": low2, "u_high2": high2}
        fbo = self._masked_fbo[0] if mask else self._fbo[0]
        if region is not None:
            fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        if mask:
            with depth_test(self.gpu, "1"):     # always: every pixel writes its mask depth
                self.shade("nms.frag", defines, fbo, tex, uni, region)
        else:
            self.shade("nms.frag", defines, fbo, tex, uni, region)


class SubpixelPass(Pass):
    """Eq. (8): the 3-point Lagrange fit along the gradient's dominant axis (the GL 3.3 and the
    capped-growth paths; the compute path does it in its output pass). With ``P`` it also
    writes the outline code of every edge pixel (``self.codes``, see subpixel.frag)."""

    name = "subpixel"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 2, "f4")
        self.codes = Target(self.res, 1, "f1")
        self._fbos: dict = {}

    def _fbo(self, with_codes: bool, mask):
        """The framebuffer of the offsets (+ codes) (+ the mask as depth, not written)."""
        atts = (self.out.texture,) + ((self.codes.texture,) if with_codes else ())
        self._fbos[with_codes] = mrt_framebuffer(self.res, self._fbos.get(with_codes), *atts,
                                                 depth=mask, depth_write=False)
        return self._fbos[with_codes][0]

    def render(self, edges, grad, magnitude, enabled: bool = True, mask=None,
               P: int | None = None, tile=(0, 0)) -> moderngl.Texture:
        """``mask`` (``NMSPass.mask``): only candidate pixels (edges are candidates) are
        evaluated; the others keep the cleared offset 0 (and code 0). ``tile``: the tile of an
        atlas page (``Frame.tile``: the outline codes are rounded within it)."""
        size = edges.size
        self.out.ensure(size)
        if P is not None:
            self.codes.ensure(size)
        fs = self.fullscreen("subpixel.frag", {"DISABLED": not enabled,
                                               "OUTLINE_CODE": P is not None,
                                               "PIXEL_P": P or 1})
        tex = {"u_edges": edges, "u_grad": grad, "u_magnitude": magnitude}
        uni = {"u_blocks": block_grid(size, P),
               "u_tile": tuple(int(v) for v in tile)} if P else {}
        fbo = self._fbo(P is not None, mask)
        if mask is None:
            fs.draw(fbo, tex, uni)
            return self.out.texture
        self.out.fbo.clear(0.0, 0.0, 0.0, 0.0)
        if P is not None:
            self.codes.fbo.clear(0.0, 0.0, 0.0, 0.0)
        with depth_test(self.gpu, ">"):
            fs.draw(fbo, tex, uni)
        return self.out.texture


class GeometryEdgePass(Pass):
    """Stage 7b: depth, normal and object-id discontinuities of the G-buffer."""

    name = "geometry_edges"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f1")

    def render(self, normal_depth, ids, params: EdgeParams,
               region: Region | None = None) -> moderngl.Texture:
        """``region``: shade only its tiles; elsewhere no pixel is covered, and an edge goes
        on a covered pixel (the nearer side), so the rest is 0."""
        self.out.ensure(normal_depth.size)
        if region is not None:
            self.out.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.shade("geometry_edges.frag", None, self.out.fbo,
                   {"u_normal_depth": normal_depth, "u_id": ids}, {
                       "u_depth_threshold": params.depth_threshold,
                       "u_cos_normal": math.cos(math.radians(params.normal_threshold)),
                       "u_use_ids": params.object_ids,
                   }, region)
        return self.out.texture


class CombinePass(Pass):
    """Union of the image and geometry edge maps (``edge.source = both``)."""

    name = "edge_union"

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.out = Target(self.res, 1, "f1")

    def render(self, a, b, region: Region | None = None) -> moderngl.Texture:
        """``region``: both maps are 0 outside its tiles, so only they are shaded."""
        self.out.ensure(a.size)
        if region is not None:
            self.out.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.shade("edge_union.frag", None, self.out.fbo, {"u_a": a, "u_b": b}, region=region)
        return self.out.texture


@dataclass
class EdgeResult:
    """The textures of the edge stages of one frame (None where a stage did not run)."""

    blur: moderngl.Texture | None = None
    grad: moderngl.Texture | None = None
    magnitude: moderngl.Texture | None = None
    nms: moderngl.Texture | None = None
    image_edges: moderngl.Texture | None = None
    geometry_edges: moderngl.Texture | None = None
    edges: moderngl.Texture | None = None
    subpixel: moderngl.Texture | None = None
    outline: moderngl.Texture | None = None   # block-grid outline mask, when scattered here
    outline_codes: moderngl.Texture | None = None   # growth path: where refined points land


class EdgeDetector:
    """Runs the edge stages an ``EdgeStep`` names, on one grid; the others cost nothing."""

    outputs = (Output("blur", read_float, range=(0.0, 255.0)),
               Output("gx", read_channel(0), channel=0, range=(-400.0, 400.0)),
               Output("gy", read_channel(1), channel=1, range=(-400.0, 400.0)),
               Output("magnitude", read_float, range=(0.0, 400.0)),
               Output("nms", read_float, range=(0.0, 400.0)),
               Output("edges", read_edge),
               Output("subpixel", read_float, range=(-1.5, 1.5)),
               Output("geometry_edges", read_edge, view="never"))

    #: the stage -> texture of an EdgeResult ("gx" and "gy" share the gradient texture)
    RESULT = {"blur": "blur", "gx": "grad", "gy": "grad", "magnitude": "magnitude",
              "nms": "nms", "geometry_edges": "geometry_edges", "edges": "edges",
              "subpixel": "subpixel"}

    def __init__(self, gpu) -> None:
        self.blur = BlurPass(gpu)
        self.sobel = SobelPass(gpu)
        self.nms = NMSPass(gpu)
        self.hysteresis = HysteresisPass(gpu)
        self.subpixel = SubpixelPass(gpu)
        self.geometry = GeometryEdgePass(gpu)
        self.union = CombinePass(gpu)
        self.gray = GrayPass(gpu)      # the block grid's greyscale (edges on blocks)
        self.passes = (self.blur, self.sobel, self.nms, self.hysteresis, self.subpixel,
                       self.geometry, self.union, self.gray)

    def run(self, step: EdgeStep, ctx) -> None:
        """The edge stages ``step`` names, on the greyscale of its grid (on the block grid, of
        the pixelated blocks unless the block lighting wrote it); every stage texture that
        ran is kept on the frame, the outline sources are put for the outline step."""
        if step.block_gray:
            gray = self.gray.render(ctx.get("pixelated"))
            ctx.tick("gray")
        else:
            gray = ctx.get("gray")
        r = self._detect(step, gray, ctx.params.edge, ctx,
                         ctx.region if step.maskable else None)
        for name, attr in self.RESULT.items():
            tex = getattr(r, attr)
            if tex is not None:
                ctx.keep(name, tex)
        ctx.put("outline_scattered", r.outline)
        ctx.put("outline_codes", r.outline_codes)

    def _detect(self, step: EdgeStep, gray, params: EdgeParams, ctx,
                region: Region | None) -> EdgeResult:
        """``gray``: the 0..255 greyscale texture; ``region`` (``coverage.Region``, radius
        blur R + 1): blur, Sobel and NMS shade only its tiles, the same outputs bit for bit.
        With ``step.scatter_outline`` the compute hysteresis fills the block-grid outline
        target (``r.outline``); with ``step.outline_codes`` the sub-pixel pass writes the
        growth path's outline codes (``r.outline_codes``) for ``OutlinePass``."""
        tick, P = ctx.tick, ctx.pixel_size
        r = EdgeResult()
        if step.canny:
            r.blur = self.blur.render(gray, params, region)
            tick("blur")
            self.sobel.render(r.blur, params, region)
            r.grad, r.magnitude = self.sobel.grad.texture, self.sobel.magnitude.texture
            tick("sobel")
            use_list = step.hysteresis == Hysteresis.LIST
            self.nms.render(r.grad, r.magnitude, params,
                            self.hysteresis.candidates if use_list else None,
                            mask=not use_list, region=region)
            r.nms = self.nms.nms.texture
            tick("nms")
            if use_list:
                outline = None
                if step.scatter_outline:
                    outline = self.hysteresis.outline_blocks
                    outline.ensure(block_grid(gray.size, P))
                r.image_edges, r.subpixel = self.hysteresis.render_list(
                    r.grad, r.magnitude, step.refine, outline, P, step.keep_subpixel,
                    ctx.frame.tile)
                if outline is not None:
                    r.outline = outline.texture
            else:
                r.image_edges = self.hysteresis.render_grow(self.nms.cls.texture,
                                                            step.grow_passes,
                                                            mask=self.nms.mask)
            tick("hysteresis")
            if step.subpixel_pass:
                codes = step.outline_codes
                r.subpixel = self.subpixel.render(r.image_edges, r.grad, r.magnitude,
                                                  enabled=step.refine,
                                                  mask=None if use_list else self.nms.mask,
                                                  P=P if codes else None,
                                                  tile=ctx.frame.tile)
                if codes:
                    r.outline_codes = self.subpixel.codes.texture
                tick("subpixel")
        if step.geometry:
            r.geometry_edges = self.geometry.render(ctx.get("normal"), ctx.get("ids"), params,
                                                    region)
            tick("geometry_edges")
        if r.image_edges is not None and r.geometry_edges is not None:
            r.edges = self.union.render(r.image_edges, r.geometry_edges, region)
        else:
            r.edges = r.image_edges if r.image_edges is not None else r.geometry_edges
        return r

    def release(self) -> None:
        for p in self.passes:
            p.release()
