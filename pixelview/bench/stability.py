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

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..params import ChainParams
from ..params_cli import OneLineParser, parse_size
from ..pipeline import headless_pipeline
from ..request import RenderRequest
from ..scene.camera import Camera
from ..scene.default import load_default_scene
from ..scene.load import load_scene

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


def format_variants(rows) -> str:
    lines = ["| orthographic orbit, snapped camera | spurious (mean) | spurious (worst step) | "
             "naive change |", "|---|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['label']} | {100 * r['spurious']:.3f} % | {100 * r['worst']:.3f} % | "
                     f"{100 * r['naive']:.2f} % |")
    return "\n".join(lines)


def format_table(rows) -> str:
    lines = ["| projection | move | camera | dither anchor | spurious (mean) | spurious (worst "
             "step) | naive change |", "|---|---|---|---|---:|---:|---:|"]
    best = {}
    for r in rows:
        k = (r["projection"], r["move"])
        if k not in best or r["spurious"] < best[k]["spurious"]:
            best[k] = r
    for r in rows:
        mark = " **(best)**" if best[(r["projection"], r["move"])] is r else ""
        lines.append(f"| {r['projection']} | {r['move']} | {r['camera']} | {r['anchor']}{mark} | "
                     f"{100 * r['spurious']:.3f} % | {100 * r['worst']:.3f} % | "
                     f"{100 * r['naive']:.2f} % |")
    return "\n".join(lines)


def change_map(a: FrameData, b: FrameData) -> np.ndarray:
    """An RGB picture of B: grey where tracked and unchanged, red where spuriously changed,
    blue where not tracked (disoccluded), dark where background."""
    H, W = b.depth.shape
    cov = b.depth > 0
    X = world_points(b.depth, b.camera)
    xa, ya, za = project(X, a.camera, (W, H))
    ix = np.clip(np.nan_to_num(np.floor(xa + 0.5)), 0, W - 1).astype(np.int64)
    iy = np.clip(np.nan_to_num(np.floor(ya + 0.5)), 0, H - 1).astype(np.int64)
    inside = cov & (xa > -0.5) & (xa < W - 0.5) & (ya > -0.5) & (ya < H - 0.5)
    da = a.depth[iy, ix]
    tracked = inside & (da > 0) & (a.ids[iy, ix] == b.ids) & \
        (np.abs(da - za) <= DEPTH_TOLERANCE * np.maximum(za, 1e-30))
    diff = np.any(b.image != a.image[iy, ix], axis=-1)
    grey = (0.35 * b.image.mean(axis=-1) + 60).astype(np.uint8)
    out = np.zeros((H, W, 3), np.uint8)
    out[cov] = np.stack([grey] * 3, axis=-1)[cov]
    out[cov & ~tracked] = (40, 60, 200)
    out[tracked & diff] = (255, 40, 40)
    return out


DESCRIPTION = __doc__.split("\n\n")[0]


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The options of ``pixelview bench stability``."""
    ap.add_argument("--model", help="model to render (default: the bundled scene)")
    ap.add_argument("--size", default=(320, 200), type=parse_size, metavar="WxH",
                    help="render size (default 320x200)")
    ap.add_argument("--frames", type=int, default=9, help="frames per sequence (default 9)")
    ap.add_argument("--pixel-size", type=int, default=None, help="PixelSize (default: schema)")
    ap.add_argument("--output", "-o", help="write the Markdown report here (e.g. "
                    "docs/stability.md)")
    ap.add_argument("--images", help="write example PNGs into this folder")


def main(argv=None) -> int:
    """``python -m pixelview.bench.stability`` (the same as ``pixelview bench stability``)."""
    ap = OneLineParser(prog="pixelview bench stability", description=DESCRIPTION)
    add_arguments(ap)
    return command(ap.parse_args(list(argv or [])))


def command(args) -> int:
    """``pixelview bench stability`` with parsed ``args``."""
    size = tuple(args.size)
    base = ChainParams().set("camera", distance=DISTANCE)
    if args.pixel_size:
        base = base.set("pixelate", pixel_size=args.pixel_size)
    t0 = time.perf_counter()

    def progress(r):
        print(f"  {r['projection']:12s} {r['move']:5s} {r['camera']:4s} {r['anchor']:7s} "
              f"spurious {100 * r['spurious']:7.3f} %  naive {100 * r['naive']:6.2f} %  "
              f"({r['seconds']:.1f} s)", file=sys.stderr, flush=True)

    rows = run(args.model, size, args.frames, base=base, progress=progress)
    variants = run_variants(args.model, size, args.frames, base=base,
                            progress=lambda r: print(f"  orbit variant {r['label']:40s} "
                                                     f"{100 * r['spurious']:7.3f} %",
                                                     file=sys.stderr, flush=True))
    print(format_table(rows))
    print()
    print(format_variants(variants))
    if args.output:
        write_report(rows, variants, args.output, args.images, size, args.frames, args.model,
                     base, time.perf_counter() - t0)
    elif args.images:
        write_images(args.images, args.model, size, base)
    return 0


def write_images(folder, model, size, base: ChainParams) -> list[str]:
    """Filmstrips and change maps of a few sequences (docs/stability.md)."""
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    with headless_pipeline(_scene(model)) as pipe:
        for name, proj, move, snap, anchor in (
                ("pan_ortho_free_screen", "orthographic", "pan", False, "screen"),
                ("pan_ortho_snap_block", "orthographic", "pan", True, "block"),
                ("orbit_ortho_free_screen", "orthographic", "orbit", False, "screen"),
                ("orbit_ortho_snap_surface", "orthographic", "orbit", True, "surface")):
            p = bench_params(size, proj, snap, anchor, base)
            _, _, _, kept = run_sequence(pipe, p, move, 3, keep=True)
            a, b = kept[1], kept[2]
            ys, xs = np.nonzero((a.depth > 0) | (b.depth > 0))
            m = 8
            y0, y1 = max(0, ys.min() - m), min(a.depth.shape[0], ys.max() + m + 1)
            x0, x1 = max(0, xs.min() - m), min(a.depth.shape[1], xs.max() + m + 1)
            strip = np.concatenate([a.image[y0:y1, x0:x1], b.image[y0:y1, x0:x1],
                                    change_map(a, b)[y0:y1, x0:x1]], axis=1)
            path = folder / f"stability_{name}.png"
            Image.fromarray(strip).resize((strip.shape[1] * 2, strip.shape[0] * 2),
                                          Image.NEAREST).save(path)
            written.append(str(path))
    return written


def findings(rows, variants) -> list[str]:
    """The reading of the tables, with their numbers."""
    def get(proj, move, cam, anchor):
        return next(100 * r["spurious"] for r in rows if (r["projection"], r["move"], r["camera"],
                                                          r["anchor"]) == (proj, move, cam, anchor))

    def var(label):
        return next((100 * r["spurious"] for r in variants if r["label"].startswith(label)),
                    float("nan"))

    o, q = "orthographic", "perspective"
    return [
        "## Reading",
        "",
        f"- **Orthographic pan**: the snapped camera with the block or surface anchor changes "
        f"{get(o, 'pan', 'snap', 'block'):.3f} % of the pixels: every frame is the previous one "
        "moved by whole blocks (tested: `tests/test_pixel_stable.py`). The free camera resamples "
        "the scene at a new sub-block phase every frame "
        f"({get(o, 'pan', 'free', 'screen'):.1f} %); "
        "the snapped camera with the paper's screen-anchored dither keeps the pattern on the "
        f"screen while the scene moves by a block every fourth frame "
        f"({get(o, 'pan', 'snap', 'screen'):.1f} % on average, half the pixels on those frames).",
        f"- **Perspective pan**: as a lens shift the pan has no parallax, so it is as stable as "
        f"the orthographic one: {get(q, 'pan', 'snap', 'block'):.3f} % (a pixel or two on an "
        "edge where float32 rounding of the shifted projection tips a Canny decision). The first "
        "scheme tried, moving the eye and snapping the target to the lattice of the target "
        "plane, left 12.8 % of the pixels changing on a one-block pan (320x200, PixelSize 4): "
        "only the target plane lands on whole blocks, nearer and farther geometry moves by "
        "fractions (parallax).",
        f"- **Orbit**: no camera scheme pins the pixels (every point moves by its own sub-block "
        f"amount); the best mode is the screen anchor ({get(o, 'orbit', 'snap', 'screen'):.1f} % "
        f"orthographic, {get(q, 'orbit', 'snap', 'screen'):.1f} % perspective; the block anchor "
        "is the same pattern when nothing pans). The surface anchor keeps the pattern on the "
        f"surfaces (what the paper calls the dither looking detached) but flickers more "
        f"({get(o, 'orbit', 'snap', 'surface'):.1f} % / {get(q, 'orbit', 'snap', 'surface'):.1f} %"
        "): its world cells, 1 to 2 blocks on screen, are sampled once per block, and as the view "
        "turns their borders cross the block centres at different times. Of the orbit's "
        f"changes, plain quantisation without dither leaves {var('no dither'):.1f} %: the rest "
        "is the dither; a coarser pattern (DitherSize 2) brings it to "
        f"{var('DitherSize 2, screen'):.1f} %.",
    ]


def write_report(rows, variants, path, images, size, frames, model, base, seconds) -> None:
    path = Path(path)
    pics = write_images(images, model, size, base) if images else []
    P = base.pixelate.pixel_size
    body = [
        "# Pixel stability: what changes when the camera moves",
        "",
        "Produced by `pixelview bench stability -o docs/stability.md --images docs/images` "
        f"({model or 'the bundled scene'}, {size[0]}x{size[1]}, PixelSize {P}, {frames} frames "
        f"a sequence, {seconds:.0f} s on Mesa llvmpipe). Method: `pixelview/bench/stability.py` "
        "(module docstring); definitions below.",
        "",
        "- **spurious**: pixels whose colour changed although the surface point they show was "
        "visible in the previous frame at the place the camera motion predicts (reprojection "
        "through depth and both cameras, same object, depth within 1 %), as a fraction of the "
        "pixels that show geometry; mean over the steps, and the worst step. Pixels within "
        f"{BORDER_BLOCKS} blocks of the image border are not counted (the border cuts their "
        "neighbourhood, so any pan changes them).",
        "- **naive change**: pixels that differ from the previous frame at the same place (all "
        "pixels): what a plain image diff sees, motion included.",
        f"- **pan**: the orbit target moves {PAN_STEP[0]} block right and {PAN_STEP[1]} block up "
        f"per frame; **orbit**: {ORBIT_STEP} degree of yaw per frame.",
        "- **camera**: `free` = `camera.snap` off (the eye moves with the pan); `snap` = the eye "
        "orbits the scene centre and the pan is a lens shift by whole blocks (docs/algorithm.md, "
        "\"Pixel-stable camera\"); the sub-block remainder is shown by the viewer as a shift of "
        "the whole image, which changes no content.",
        "- **dither anchor**: `dither.anchor` (docs/algorithm.md, \"Dither anchors\").",
        f"- Every camera frames the bounding sphere (`camera.distance = {base.camera.distance}`)"
        "; lighting is diffuse only (`Ks = 0`); everything else is the schema's default.",
        "",
        format_table(rows),
        "",
        *findings(rows, variants),
        "",
        "What else moves the orbit numbers (the same orbit, orthographic, snapped camera, one "
        "change each):",
        "",
        format_variants(variants),
        "",
        "Pictures: each strip shows two consecutive frames and the change map of the second "
        "(grey: tracked and unchanged; red: spurious change; blue: not visible in the first "
        "frame).",
        "",
    ]
    for pic in pics:
        rel = Path(pic).relative_to(path.parent) if Path(pic).is_relative_to(path.parent) \
            else Path(pic)
        body.append(f"![{Path(pic).stem}]({rel.as_posix()})")
        body.append("")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(body), encoding="utf-8")


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
