"""``pixelview bench stability``: how much of the image changes under small camera moves
beyond what the motion itself explains (``docs/stability.md``).

Metric (``spurious_change``): for two consecutive frames A and B, every pixel of B that shows
geometry is carried back to A: its world point (from B's depth and camera) is projected into A;
the pixel is *tracked* when it lands inside A on a pixel that shows the same object at the same
depth (within 1 %), i.e. the same surface point was visible in both frames. The motion explains
``B(x) = A(x_A)`` (the surface carried its colour along); a tracked pixel whose final colour
differs is a *spurious* change: pixel-art crawl (block boundaries moving over the surface),
a dither pattern swimming over the surface, outlines flickering. The fraction reported is
``spurious pixels / pixels of B that show geometry`` (disoccluded pixels count in the
denominator only: their change is explained by the motion). Pixels within ``BORDER_BLOCKS``
blocks of the image border are left out of both: the image border cuts their neighbourhood
(blur, Sobel, the block grid), so any pan changes them; that is the frame's edge, not the
scene flickering.

Sequences: pans by fractions of a block (``PAN_STEP`` blocks per frame along x and y) and orbits
by ``ORBIT_STEP`` degrees of yaw, orthographic and perspective, with the free or the snapped
camera (``camera.snap``) and the three dither anchors (``dither.anchor``). All cameras frame the
bounding sphere (the scale does not change with the view), and lighting is diffuse only
(``lighting.Ks = 0``): a specular highlight moves with the eye by design, that change is real.
The snapped camera's sub-block remainder is a rigid shift of the whole image when shown (the
viewer applies it); the metric compares the images the chain produced.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..params import ChainParams
from ..chain.pipeline import headless_pipeline
from ..chain.request import RenderRequest
from ..scene.camera import Camera
from ..scene.default import load_default_scene
from ..scene.readers.load import load_scene

PAN_STEP = (0.25, 0.1)     # blocks per frame (x right, y up)
DISTANCE = 0.6             # camera.distance: the bounding sphere frames loosely
ORBIT_STEP = 0.5           # degrees of yaw per frame
DEPTH_TOLERANCE = 0.01     # relative: the same surface point in both frames
BORDER_BLOCKS = 2          # pixels this many blocks from the image border are not counted


def _scene(model):
    """The model at ``model``, or the bundled scene when it is None."""
    return load_scene(model) if model else load_default_scene()


@dataclass
class FrameData:
    """What the metric reads of a frame: the final image and the full-resolution G-buffer."""

    image: np.ndarray      # H x W x 3 uint8
    depth: np.ndarray      # H x W float (0 = background)
    ids: np.ndarray        # H x W float
    camera: Camera


@dataclass
class Change:
    spurious: int          # tracked pixels whose colour changed
    tracked: int           # pixels of B whose surface point was visible in A
    covered: int           # pixels of B that show geometry
    changed: int           # pixels of B that differ from A at the same place (naive)
    pixels: int

    @property
    def fraction(self) -> float:
        return self.spurious / self.covered if self.covered else 0.0

    @property
    def naive(self) -> float:
        return self.changed / self.pixels if self.pixels else 0.0


def capture(frame) -> FrameData:
    """The final image and G-buffer of a pipeline Frame (full-resolution lighting)."""
    depth = frame.read("depth").astype(np.float64)
    if depth.shape[::-1] != tuple(frame.size):
        raise ValueError("the stability metric needs lighting.resolution = full")
    return FrameData(image=frame.final_rgba8()[..., :3].copy(), depth=depth,
                     ids=frame.read("ids").astype(np.float64), camera=frame.camera)


def _half(cam: Camera) -> tuple[float, float]:
    if cam.ortho:
        return cam.half_width, cam.half_height
    t = math.tan(math.radians(cam.fovy) / 2.0)
    return t * cam.aspect, t


def world_points(depth: np.ndarray, cam: Camera) -> np.ndarray:
    """World positions (H x W x 3) of the pixels (stage 0's reconstruction, then view^-1)."""
    H, W = depth.shape
    ox, oy = cam.pixel_offset
    nx = (np.arange(W) + ox + 0.5) / W * 2.0 - 1.0
    ny = 1.0 - (np.arange(H) + oy + 0.5) / H * 2.0
    hx, hy = _half(cam)
    z = depth
    sx = z if not cam.ortho else np.ones_like(z)
    p = np.stack([nx[None, :] * hx * sx, ny[:, None] * hy * sx, -z], axis=-1)
    inv = np.linalg.inv(cam.view)
    return p @ inv[:3, :3].T + inv[:3, 3]


def project(points: np.ndarray, cam: Camera, size) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel coordinates (continuous, pixel centres at integers) and view depth of world
    points in camera ``cam``."""
    W, H = size
    v = points @ cam.view[:3, :3].T + cam.view[:3, 3]
    z = -v[..., 2]
    hx, hy = _half(cam)
    div = np.ones_like(z) if cam.ortho else np.where(z > 0, z, np.nan)
    ndx, ndy = v[..., 0] / (hx * div), v[..., 1] / (hy * div)
    ox, oy = cam.pixel_offset
    return (ndx + 1.0) * 0.5 * W - 0.5 - ox, (1.0 - ndy) * 0.5 * H - 0.5 - oy, z


def _inner(H: int, W: int, border: int) -> np.ndarray:
    m = np.zeros((H, W), dtype=bool)
    m[border:H - border, border:W - border] = True
    return m


def spurious_change(a: FrameData, b: FrameData, border: int = 0) -> Change:
    """Pixels of B whose colour changed beyond what the camera motion from A to B explains
    (module docstring); pixels within ``border`` pixels of the image border are not counted."""
    H, W = b.depth.shape
    cov = (b.depth > 0) & _inner(H, W, border)
    X = world_points(b.depth, b.camera)
    xa, ya, za = project(X, a.camera, (W, H))
    ix = np.floor(xa + 0.5)
    iy = np.floor(ya + 0.5)
    inside = cov & np.isfinite(ix) & np.isfinite(iy) & (ix >= 0) & (ix < W) & (iy >= 0) & (iy < H)
    ixc = np.clip(np.nan_to_num(ix), 0, W - 1).astype(np.int64)
    iyc = np.clip(np.nan_to_num(iy), 0, H - 1).astype(np.int64)
    da = a.depth[iyc, ixc]
    tracked = inside & (da > 0) & (a.ids[iyc, ixc] == b.ids) & \
        (np.abs(da - za) <= DEPTH_TOLERANCE * np.maximum(za, 1e-30))
    diff = np.any(b.image != a.image[iyc, ixc], axis=-1)
    naive = np.any(b.image != a.image, axis=-1) & _inner(H, W, border)
    return Change(spurious=int(np.count_nonzero(tracked & diff)),
                  tracked=int(np.count_nonzero(tracked)), covered=int(np.count_nonzero(cov)),
                  changed=int(np.count_nonzero(naive)),
                  pixels=int(np.count_nonzero(_inner(H, W, border))))


def camera_moves(base: ChainParams, move: str, frames: int, block_world: float,
                 radius: float):
    """The camera parameters of a sequence: ``move`` = 'pan' (PAN_STEP blocks a frame) or
    'orbit' (ORBIT_STEP degrees of yaw a frame)."""
    cam = base.camera
    out = []
    for k in range(frames):
        if move == "pan":
            out.append(cam.replace(pan_x=cam.pan_x + k * PAN_STEP[0] * block_world / radius,
                                   pan_y=cam.pan_y + k * PAN_STEP[1] * block_world / radius))
        else:
            out.append(cam.replace(yaw=cam.yaw + k * ORBIT_STEP))
    return out


#: the stability runs frame the bounding sphere: the scale stays as the camera orbits
SPHERE = RenderRequest(framing="sphere")


def run_sequence(pipe, base: ChainParams, move: str, frames: int, keep: bool = False,
                 request: RenderRequest = SPHERE):
    """Render a sequence; returns (mean spurious fraction, mean naive fraction, per-step
    Change list, the FrameData list if ``keep``)."""
    first = pipe.render(base, request)
    cam0 = first.camera
    moves = camera_moves(base, move, frames, cam0.block_world, cam0.scene_radius)
    prev, changes, kept = None, [], []
    border = BORDER_BLOCKS * base.pixelate.pixel_size
    for cp in moves:
        fd = capture(pipe.render(base.replace(camera=cp), request))
        if prev is not None:
            changes.append(spurious_change(prev, fd, border))
        if keep:
            kept.append(fd)
        prev = fd
    frac = float(np.mean([c.fraction for c in changes])) if changes else 0.0
    naive = float(np.mean([c.naive for c in changes])) if changes else 0.0
    return frac, naive, changes, kept


MODES = (("free", "screen"), ("free", "block"), ("free", "surface"),
         ("snap", "screen"), ("snap", "block"), ("snap", "surface"))


def bench_params(size, projection: str, snap: bool, anchor: str,
                 base: ChainParams | None = None) -> ChainParams:
    p = base or ChainParams()
    return (p.set("output", size=tuple(size))
            .set("lighting", Ks=0.0)
            .set("camera", projection=projection, snap=snap,
                 distance=DISTANCE if base is None else p.camera.distance)
            .set("dither", anchor=anchor))


def run(model=None, size=(320, 200), frames=9, moves=("pan", "orbit"),
        projections=("orthographic", "perspective"), base: ChainParams | None = None,
        progress=None):
    """Every (projection, move, camera, anchor) sequence; returns a list of row dicts."""
    rows = []
    with headless_pipeline(_scene(model)) as pipe:
        for proj in projections:
            for move in moves:
                for cam_mode, anchor in MODES:
                    t0 = time.perf_counter()
                    p = bench_params(size, proj, cam_mode == "snap", anchor, base)
                    frac, naive, changes, _ = run_sequence(pipe, p, move, frames)
                    rows.append(dict(projection=proj, move=move, camera=cam_mode, anchor=anchor,
                                     spurious=frac, naive=naive,
                                     worst=max(c.fraction for c in changes),
                                     seconds=time.perf_counter() - t0))
                    if progress:
                        progress(rows[-1])
    return rows


#: what else changes the orbit numbers (orthographic orbit, snapped camera), measured beside them
VARIANTS = (
    ("as in the table (screen anchor)", {}),
    ("no dither (plain quantisation)", {"dither": {"mode": "none"}}),
    ("block colour = linear-light average", {"pixelate": {"mode": "average"}}),
    ("DitherSize 2, screen anchor", {"dither": {"dither_size": 2}}),
    ("DitherSize 2, surface anchor", {"dither": {"dither_size": 2, "anchor": "surface"}}),
    ("geometry outlines instead of Canny", {"pixelate": {"geometry_outline": True},
                                            "edge": {"source": "none"}}),
    ("geometry outlines + surface anchor", {"pixelate": {"geometry_outline": True},
                                            "edge": {"source": "none"},
                                            "dither": {"anchor": "surface"}}),
)


def run_variants(model=None, size=(320, 200), frames=9, base: ChainParams | None = None,
                 progress=None):
    """The orbit under VARIANTS (orthographic, snapped camera): rows of (label, spurious)."""
    rows = []
    with headless_pipeline(_scene(model)) as pipe:
        for label, changes in VARIANTS:
            p = bench_params(size, "orthographic", True, "screen", base).apply(changes)
            frac, naive, changes_, _ = run_sequence(pipe, p, "orbit", frames)
            rows.append(dict(label=label, spurious=frac, naive=naive,
                             worst=max(c.fraction for c in changes_)))
            if progress:
                progress(rows[-1])
    return rows


DESCRIPTION = __doc__.split("\n\n")[0]
