"""The one parameter schema of pixelview.

Every parameter of the chain is defined once, here: one dataclass per stage (the pixel-art
stages in ``params_art.py``, sprite sheets in ``params_sprites.py``, per-object settings in
``params_objects.py``, how a field is declared in ``param_fields.py``). Each field carries
its default (the dataclass default), its range or choices, its help text and its command-line
name in the field metadata. The CLI (``pixelview.cli``), the viewer panel, the shader uniforms
(each pass reads its dataclass) and the float64 reference (``pixelview.reference``) all read these
classes; nothing else defines a default.

Equation numbers refer to the paper (Hou et al. 2023; ``docs/algorithm.md``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from .errors import ParamError
from .param_fields import MAX_TOON_BANDS, P, Params  # how a field is declared and checked
from .params_art import ArtParams       # the pixel-art stages (issue 20)
from .params_objects import ObjectParams, objects_from_dict   # per-object settings
from .params_sprites import SpritesParams                     # sprite sheets


#: most point lights (the lighting shader's light array holds 2 entries per light)
MAX_LIGHTS = 128


@dataclass(frozen=True)
class LightingParams(Params):
    """Section 3.1: Lambert diffuse with scatter sqrt(N) (eq. 1), Blinn-Phong specular with
    occlusion M and sharpness beta (eq. 2, 3), summed over the lights (3.1.4)."""

    N: float = P(0.8, "scatter control N of eq. 1 (diffuse scales by sqrt(N); paper: 0.5..1)",
                 lo=0.0, hi=4.0, cli="--N", step=0.01)
    I: float = P(1.0, "diffuse intensity I of eq. 1, as the irradiance one light gives the scene "
                 "centre (the light's intensity is I * d^2 for a light at distance d)",
                 lo=0.0, hi=100.0, cli="--intensity", step=0.01)
    Ks: float = P(0.4, "specular coefficient Ks of eq. 2", lo=0.0, hi=10.0, cli="--Ks", step=0.01)
    M: float = P(1.0, "occlusion (masking) factor M of eq. 2", lo=0.0, hi=1.0, cli="--M",
                 step=0.01)
    beta: float = P(32.0, "specular sharpness beta of eq. 2", lo=0.0, hi=1024.0, cli="--beta",
                    log=True)
    Ip: float = P(1.0, "specular light intensity Ip of eq. 2", lo=0.0, hi=100.0, cli="--Ip",
                  step=0.01)
    lights: int = P(2, "number of point lights, placed automatically around the scene",
                    lo=1, hi=MAX_LIGHTS, cli="--lights")
    normalize: bool = P(True, "divide I and Ip by the light count, so adding lights does not "
                        "blow the image out")
    half_lambert: bool = P(False, "half-Lambert wrap ((0.5 cos(theta) + 0.5)^2) instead of "
                           "cos(theta) in eq. 1 (the paper's cartoon alternative)")
    ambient: float = P(0.06, "ambient term, ambient * kd (not in the paper; 0 = off)",
                       lo=0.0, hi=1.0, step=0.01)
    alpha: str = P("normal", "angle alpha of eq. 2: 'normal' = between N and H (Blinn-Phong), "
                   "'view' = between V and H (the paper's literal text)",
                   choices=("normal", "view"), cli="--alpha")
    resolution: str = P("full", "where lighting is evaluated: 'full' = every pixel (the paper), "
                        "'block' = one sample per pixel block (fast path)",
                        choices=("full", "block"), cli="--lighting-resolution")
    toon_bands: int = P(0, "toon: each light's diffuse cos(theta) of eq. 1 quantised into this "
                        "many bands (0 = off: the paper's smooth shading; docs/toon.md)",
                        lo=0, hi=MAX_TOON_BANDS, cli="--toon-bands")
    toon_thresholds: str = P("", "toon: the band edges in cos(theta), comma-separated, "
                             "ascending in 0..1, one fewer than toon_bands ('' = evenly "
                             "spaced k / bands)", cli="--toon-thresholds")
    toon_softness: float = P(0.0, "toon: width in cos(theta) of the smooth step at each band "
                             "edge (0 = hard edges)", lo=0.0, hi=0.5, cli="--toon-softness",
                             step=0.005)
    rim: float = P(0.0, "rim light strength: rim * rim_color * (1 - n.v)^rim_power added to "
                   "the radiance, a Fresnel-style term (0 = off; docs/toon.md)", lo=0.0,
                   hi=10.0, cli="--rim", step=0.01)
    rim_power: float = P(4.0, "rim light: exponent of (1 - n.v); larger = a thinner rim",
                         lo=1.0, hi=64.0, cli="--rim-power", log=True)
    rim_color: tuple = P((1.0, 1.0, 1.0), "rim light colour (sRGB, 0..1)", cli="--rim-color")

    def _check(self) -> None:
        if self.toon_bands == 1:
            raise ParamError("lighting.toon_bands must be 0 (off) or 2..16, not 1")
        toon_thresholds(self)
        if len(self.rim_color) != 3 or any(not (0.0 <= c <= 1.0) for c in self.rim_color):
            raise ParamError("lighting.rim_color must be three numbers in 0..1")


def toon_thresholds(params: "LightingParams") -> tuple[float, ...]:
    """The ``toon_bands - 1`` band edges of ``params`` (evenly spaced ``k / bands`` unless
    ``toon_thresholds`` lists them); empty when toon bands are off. Raises ParamError for a list
    of the wrong length, out of 0..1 or not ascending."""
    n = params.toon_bands
    text = str(params.toon_thresholds).replace(" ", "")
    if n < 2:
        return ()
    if not text:
        return tuple(k / n for k in range(1, n))
    try:
        ts = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise ParamError(f"lighting.toon_thresholds must be numbers separated by commas, not "
                         f"{params.toon_thresholds!r}") from None
    if len(ts) != n - 1:
        raise ParamError(f"lighting.toon_thresholds needs {n - 1} values for {n} bands, "
                         f"not {len(ts)}")
    if any(not (0.0 <= t <= 1.0) for t in ts) or any(b <= a for a, b in zip(ts, ts[1:])):
        raise ParamError(f"lighting.toon_thresholds must ascend strictly within 0..1, not "
                         f"{params.toon_thresholds!r}")
    return ts


@dataclass(frozen=True)
class EdgeParams(Params):
    """Section 3.2: greyscale, Gaussian (eq. 6, 7), Sobel (eq. 4, 5), non-maximum suppression,
    double threshold and hysteresis (Canny), sub-pixel refinement (eq. 8)."""

    source: str = P("image", "edge source: 'image' = Canny on the lit image (the paper), "
                    "'geometry' = depth/normal/object-ID discontinuities, 'both', 'none'",
                    choices=("image", "geometry", "both", "none"), cli="--edges")
    blur_size: int = P(3, "Gaussian kernel size (odd; 3 = eq. 6; 1 = no blur)", lo=1, hi=15,
                       cli="--blur-size")
    sigma: float = P(1.0, "Gaussian sigma of eq. 7", lo=0.1, hi=10.0, cli="--sigma", step=0.01)
    low: float = P(40.0, "Canny low threshold, in the units of OpenCV's "
                   "cv2.Canny(img8, low, high, L2gradient=True)", lo=0.0, hi=2000.0,
                   cli="--canny-low")
    high: float = P(100.0, "Canny high threshold (OpenCV units)", lo=0.0, hi=2000.0,
                    cli="--canny-high")
    canny_8bit: bool = P(False, "round the blurred greyscale to 8 bits before Sobel, as "
                         "OpenCV's 8-bit Canny input is", cli="--canny-8bit")
    hysteresis_passes: int = P(0, "hysteresis: 0 = exact (the flood fill from strong pixels); "
                               "n > 0 = at most n 3x3 growth passes (a speed knob)",
                               lo=0, hi=100000, cli="--hysteresis-passes")
    subpixel: bool = P(True, "sub-pixel refinement of edge positions (eq. 8, 3-point Lagrange)")
    depth_threshold: float = P(0.02, "geometry edges: relative depth jump that makes an edge",
                               lo=0.0, hi=10.0, cli="--depth-threshold", step=0.001)
    normal_threshold: float = P(45.0, "geometry edges: normal angle (degrees) that makes an "
                                "edge", lo=0.0, hi=180.0, cli="--normal-threshold")
    object_ids: bool = P(True, "geometry edges: an object-ID change makes an edge",
                         cli="--object-id-edges")
    resolution: str = P("full", "where Canny runs: 'full' = screen pixels (the paper), 'block' = "
                        "on the pixelated grid (fast path)", choices=("full", "block"),
                        cli="--edge-resolution")
    precision: str = P("fp32", "format of the edge stages' intermediates (blur, gradients, "
                       "magnitude, NMS): 'fp32', or 'fp16' (half the bytes; a speed knob where "
                       "memory bandwidth limits, not exact: edges move where values round)",
                       choices=("fp32", "fp16"), cli="--edge-precision")

    def _check(self) -> None:
        if self.blur_size % 2 != 1:
            raise ParamError(f"edge.blur_size must be odd, not {self.blur_size}")


@dataclass(frozen=True)
class PixelateParams(Params):
    """PixelSize blocks and outlines on the block grid."""

    pixel_size: int = P(4, "PixelSize: block edge in screen pixels", lo=1, hi=64,
                        cli="--pixel-size")
    mode: str = P("center", "block colour: 'center' sample, 'average' of the block (in linear "
                  "light), 'edge_aware' = average of the pixels connected to the centre without "
                  "crossing an edge", choices=("center", "average", "edge_aware"),
                  cli="--pixel-mode")
    grid: str = P("screen", "where the blocks are: 'screen' = PixelSize squares of the image; "
                  "'surface' = texels on the surfaces, one block wide at the target depth "
                  "(each pixel shows its texel's colour: the pixels stay on the body under an "
                  "orbit; docs/stability.md)", choices=("screen", "surface"),
                  cli="--pixel-grid")
    outline: bool = P(True, "draw outlines on the block grid from the edges")
    outline_width: int = P(1, "outline width in blocks", lo=1, hi=8, cli="--outline-width")
    outline_color: tuple = P((0.07, 0.05, 0.09), "outline colour (sRGB, 0..1)",
                             cli="--outline-color")
    geometry_outline: bool = P(False, "geometry outlines exactly one block wide: depth (distance "
                               "to the neighbour's tangent plane, edge.depth_threshold), normal "
                               "(edge.normal_threshold) and object-ID (edge.object_ids) jumps "
                               "between the blocks' centre samples, on the nearer block; added "
                               "to the outlines of edge.source (use --edges none for them alone)",
                               cli="--geometry-outline")
    highlight: float = P(0.0, "geometry outline: convex creases become highlights, the block "
                         "colour moved this fraction towards white and quantised without dither "
                         "(0 = convex creases are drawn as outlines)", lo=0.0, hi=1.0,
                         cli="--highlight", step=0.01)

    def _check(self) -> None:
        if len(self.outline_color) != 3 or any(not (0.0 <= c <= 1.0) for c in self.outline_color):
            raise ParamError("pixelate.outline_color must be three numbers in 0..1")


@dataclass(frozen=True)
class DitherParams(Params):
    """Section 3.3: ordered dither with the 8x8 matrix of eq. 10, index eq. 11, luminance eq. 9."""

    mode: str = P("bayer", "'bayer' = ordered dither between the two nearest levels or palette "
                  "colours; 'paper' = the paper's literal step 8, max(f, Color*X), then step 9's "
                  "mix; 'none' = plain quantisation", choices=("bayer", "paper", "none"),
                  cli="--dither")
    dither_size: int = P(1, "DitherSize: dither cell edge in blocks", lo=1, hi=64,
                         cli="--dither-size")
    levels: int = P(6, "quantisation levels per channel (evenly spaced in sRGB codes)", lo=2,
                    hi=256, cli="--levels")
    palette: str = P("", "palette: a built-in name (pico8, gameboy, nes, cga, grey4...), a Lospec "
                     ".hex or GIMP .gpl file, or 'auto' (auto_colors colours fitted to the "
                     "frame); overrides levels ('' = none)", cli="--palette")
    palette_rule: str = P("pair", "palette dither rule: 'pair' = the pair of palette colours "
                          "(among the 8 nearest) whose dithered mix is nearest in OKLab, with a "
                          "penalty on their hue spread; 'segment' = the nearest colour and the "
                          "partner whose segment passes nearest (the original stage 9 rule)",
                          choices=("pair", "segment"), cli="--palette-rule")
    hue_penalty: float = P(1.0, "palette 'pair' rule: weight of the chroma spread of a pair "
                           "(0 = best area average, larger = fewer mixed hues)", lo=0.0, hi=8.0,
                           cli="--hue-penalty", step=0.01)
    auto_colors: int = P(16, "colours of the 'auto' palette (fitted to the frame's blocks in "
                         "OKLab: median cut, then k-means)", lo=2, hi=256, cli="--auto-colors")
    anchor: str = P("screen", "what the dither pattern is fixed to: 'screen' = the block grid of "
                    "the image (the paper), 'block' = the camera's world block lattice (moves "
                    "with a snapped pan), 'surface' = the model's surface coordinates (the rest "
                    "pose of skinned and morphed meshes, the node of rigid ones: the pattern "
                    "moves with the body as it animates), 'world' = world-space coordinates of "
                    "the posed surface (the same as 'surface' for a still model)",
                    choices=("screen", "block", "surface", "world"), cli="--dither-anchor")
    X: float = P(0.6, "paper mode: the dither constant X of step 8", lo=0.0, hi=1.0, cli="--X",
                 step=0.01)
    strength: float = P(1.0, "paper mode: step 9's linear mix of the dithered and the pixelated "
                        "image", lo=0.0, hi=1.0, cli="--dither-strength", step=0.01)


def _on_step(angle: float, step: float, limit: float) -> float:
    """``angle`` rounded to the nearest whole multiple of ``step`` (halves away from zero, so
    the view is symmetric about 0), clamped to +-``limit``; ``step`` 0 leaves it as it is."""
    if step <= 0.0:
        return angle
    k = math.floor(abs(angle) / step + 0.5)
    return max(-limit, min(limit, math.copysign(k * step, angle)))


@dataclass(frozen=True)
class CameraParams(Params):
    """Orbit camera fitted to the scene bounds."""

    yaw: float = P(35.0, "orbit yaw in degrees", lo=-3600.0, hi=3600.0, cli="--yaw")
    pitch: float = P(20.0, "orbit pitch in degrees", lo=-89.9, hi=89.9, cli="--pitch")
    distance: float = P(1.0, "camera distance as a multiple of the fitted distance", lo=0.01,
                        hi=1000.0, cli="--distance", log=True)
    fov: float = P(35.0, "vertical field of view in degrees (perspective)", lo=1.0, hi=150.0,
                   cli="--fov")
    projection: str = P("perspective", "projection", choices=("perspective", "orthographic"),
                        cli="--projection")
    pan_x: float = P(0.0, "pan of the orbit target along the view's right axis, in scene radii",
                     lo=-1e6, hi=1e6, cli="--pan-x", step=0.01)
    pan_y: float = P(0.0, "pan of the orbit target along the view's up axis, in scene radii",
                     lo=-1e6, hi=1e6, cli="--pan-y", step=0.01)
    snap: bool = P(False, "pixel-stable camera: the scene is framed by its bounding sphere, "
                   "the eye orbits its centre and the pan is a lens shift by whole blocks (no "
                   "parallax: static geometry moves by exact blocks in both projections); the "
                   "viewer shows the sub-block remainder as a shift of the image", cli="--snap")
    yaw_step: float = P(0.0, "stepped rotation: the orbit's yaw moves in whole steps of this "
                        "many degrees (the nearest step is drawn; 0 = continuous)", lo=0.0,
                        hi=180.0, cli="--yaw-step", step=0.5)
    pitch_step: float = P(0.0, "stepped rotation: the orbit's pitch moves in whole steps of "
                          "this many degrees (the nearest step, clamped to the pitch range; "
                          "0 = continuous)", lo=0.0, hi=90.0, cli="--pitch-step", step=0.5)

    @property
    def view_yaw(self) -> float:
        """The yaw the camera is drawn at: ``yaw`` on its step (docs/beyond.md, "Stepped
        rotation"): every yaw within half a step of ``k yaw_step`` draws the same view."""
        return _on_step(self.yaw, self.yaw_step, 3600.0)

    @property
    def view_pitch(self) -> float:
        """The pitch the camera is drawn at: ``pitch`` on its step, inside -89.9..89.9."""
        return _on_step(self.pitch, self.pitch_step, 89.9)


@dataclass(frozen=True)
class OutputParams(Params):
    """Render target and background."""

    size: tuple = P((1280, 720), "render size W x H in pixels", cli="--size")
    background: tuple = P((0.16, 0.17, 0.22), "background colour (sRGB, 0..1)",
                          cli="--background")
    transparent: bool = P(False, "transparent background (alpha 0 where no geometry)")
    buffers: bool = P(False, "also write depth, normal and object-ID PNGs (block centre samples) "
                      "beside a render, a screenshot or a sprite sheet", cli="--buffers")

    def _check(self) -> None:
        if len(self.size) != 2 or any(int(s) != s or s < 1 or s > 16384 for s in self.size):
            raise ParamError(f"output.size must be two integers in 1..16384, not {self.size}")
        if len(self.background) != 3 or any(not (0.0 <= c <= 1.0) for c in self.background):
            raise ParamError("output.background must be three numbers in 0..1")


@dataclass(frozen=True)
class LodParams(Params):
    """Level of detail: meshes simplified for the block grid they are drawn on."""

    mode: str = P("off", "meshes simplified for the block grid where they have more triangles "
                  "than blocks ('auto' = on the fast path, lighting.resolution = block, whose "
                  "error against the exact chain it leaves unchanged; 'on' = on both paths; "
                  "'off' = the full meshes; the viewer on a software renderer starts on 'auto')",
                  choices=("auto", "on", "off"), cli="--lod")
    error: float = P(0.5, "the largest deviation of a simplified surface from the full mesh, "
                     "in blocks on screen (the level drawn is the coarsest within it)",
                     lo=0.05, hi=8.0, cli="--lod-error", log=True)

    def active(self, block_gbuffer: bool) -> bool:
        """Whether levels are drawn, for a G-buffer at the block grid or at full size."""
        return self.mode == "on" or (self.mode == "auto" and block_gbuffer)


STAGES = {
    "lighting": LightingParams,
    "edge": EdgeParams,
    "pixelate": PixelateParams,
    "dither": DitherParams,
    "camera": CameraParams,
    "output": OutputParams,
    "sprites": SpritesParams,
    "lod": LodParams,
    "art": ArtParams,
}


@dataclass(frozen=True)
class ChainParams:
    """All stages together: what a frame, a preset or a screenshot's metadata holds."""

    lighting: LightingParams = field(default_factory=LightingParams)
    edge: EdgeParams = field(default_factory=EdgeParams)
    pixelate: PixelateParams = field(default_factory=PixelateParams)
    dither: DitherParams = field(default_factory=DitherParams)
    camera: CameraParams = field(default_factory=CameraParams)
    output: OutputParams = field(default_factory=OutputParams)
    sprites: SpritesParams = field(default_factory=SpritesParams)
    lod: LodParams = field(default_factory=LodParams)
    art: ArtParams = field(default_factory=ArtParams)
    #: per-object settings set in the panel or a preset: ((object name, ObjectParams), ...),
    #: sorted by name; an entry replaces the model file's settings of that object
    #: (docs/objects.md)
    objects: tuple = ()

    def to_dict(self) -> dict:
        d = {name: getattr(self, name).to_dict() for name in STAGES}
        if self.objects:
            d["objects"] = {name: op.changed() for name, op in self.objects}
        return d

    def object(self, name: str) -> "ObjectParams | None":
        return dict(self.objects).get(name)

    def set_object(self, name: str, op: "ObjectParams | None") -> "ChainParams":
        """A copy with object ``name``'s settings replaced (None: removed, the model file's
        settings apply again)."""
        objs = {k: v for k, v in self.objects if k != name}
        if op is not None:
            objs[name] = op
        return dataclasses.replace(self, objects=tuple(sorted(objs.items())))

    @classmethod
    def from_dict(cls, d: dict) -> "ChainParams":
        kwargs = {}
        for k, v in d.items():
            if k == "objects":
                kwargs[k] = objects_from_dict(v)
                continue
            if k not in STAGES:
                raise ParamError(f"unknown parameter group {k!r}")
            if not isinstance(v, dict):
                raise ParamError(f"parameter group {k!r} must be a mapping")
            kwargs[k] = STAGES[k].from_dict(v)
        return cls(**kwargs)

    def replace(self, **stages) -> "ChainParams":
        return dataclasses.replace(self, **stages)

    def set(self, stage: str, **changes) -> "ChainParams":
        """A copy with fields of one stage changed: ``p.set('lighting', N=0.5)``."""
        return dataclasses.replace(self, **{stage: getattr(self, stage).replace(**changes)})

    def apply(self, changes: dict) -> "ChainParams":
        """A copy with ``{stage: {field: value}}`` applied: ``p.apply({'dither': {'levels': 2}})``."""
        p = self
        for stage, kv in changes.items():
            p = p.set(stage, **kv)
        return p
