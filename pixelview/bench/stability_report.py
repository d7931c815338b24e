"""The report of ``pixelview bench stability``: the Markdown tables, the findings, the
filmstrips and change maps (docs/stability.md). The measurement is ``bench/stability.py``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..params import ChainParams
from ..chain.pipeline import headless_pipeline
from ..image_files import pil
from .stability import (BORDER_BLOCKS, DEPTH_TOLERANCE, ORBIT_STEP, PAN_STEP,
                        FrameData, _scene, bench_params, project, run_sequence,
                        world_points)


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


def write_images(folder, model, size, base: ChainParams) -> list[str]:
    """Filmstrips and change maps of a few sequences (docs/stability.md)."""
    Image = pil()[0]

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
        "- Animation clips (by motion vectors), the sprite directions' turntable and rigid "
        "moves of the model: `docs/stability_animation.md` (`pixelview bench stability "
        "--animation`).",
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
