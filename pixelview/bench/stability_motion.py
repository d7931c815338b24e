"""``pixelview bench stability --animation``: flicker between animation frames and turntable
steps (docs/stability.md, "Animation" and "Turntable").

Metric (``motion_change``): the camera rows' ``spurious change`` with the motion vectors
(docs/algorithm.md, "Motion vectors") in place of the camera reprojection: every pixel of frame
B that shows geometry is carried back to frame A by its motion vector (the surface point's
position in A's pose and camera); it is *tracked* when it lands inside A on a pixel showing the
same object at the same depth (within ``DEPTH_TOLERANCE``); a tracked pixel whose final colour
differs is a spurious change. Fraction = spurious / pixels of B that show geometry, border
blocks left out, mean over the steps of a sequence.

Animation: every clip of every shared animated model (the test corpus' ``animated/`` folder,
``testing.testdata.models_dir``; or ``--model``'s) stepped at ``FPS`` frames per second, at two setups: ``64 px`` (a sprite:
orthographic snapped camera, 64 x 64 pixel-art pixels, PixelSize 4, the clip framed by its
sphere) and ``320x240`` (the default perspective camera, PixelSize 4, framed by the clip's
bounds); per dither anchor (screen, world, surface). Lighting diffuse only, as the camera rows.

Turntable: the sprite directions' views, turned 1 degree of yaw a step over ``TURN_STEPS``
steps, on a still model (the camera rows' metric: nothing but the camera moves).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

from .. import styles as named_styles
from ..params import ChainParams
from ..chain.pipeline import headless_pipeline
from ..chain.pose import Pose
from ..chain.request import RenderRequest
from ..scene.animation import fps_times
from ..scene.readers.load import load_scene
from ..testing.testdata import models_dir
from . import stability
from .stability import (BORDER_BLOCKS, DEPTH_TOLERANCE, SPHERE, Change, _inner, _scene,
                        bench_params, capture, run_sequence)

FPS = 12.0
#: the dither anchors measured, and 'none': no dither at all (plain quantisation), the floor
#: that the block grid's resampling of a moving surface leaves whatever the dither does
ANCHORS = ("none", "screen", "world", "surface")
#: (name, parameters, request framing) of the animation setups
SETUPS = (
    ("64 px", {"output": {"size": (256, 256)}, "pixelate": {"pixel_size": 4},
               "camera": {"projection": "orthographic", "snap": True}}, "sphere"),
    ("320x240", {"output": {"size": (320, 240)}, "pixelate": {"pixel_size": 4}}, "view"),
)
TURN_STEP = 1.0            # degrees of yaw per turntable step
TURN_STEPS = 8


def animated_models(root: Path | None = None) -> list[Path]:
    """The shared animated models (glTF / GLB under ``animated/``; the validator's cases are
    conformance files, not characters)."""
    base = (root or models_dir()) / "animated"
    return sorted(p for p in base.glob("*/*") if p.suffix in (".gltf", ".glb")
                  and "validator" not in p.parts[-2]) if base.is_dir() else []


def motion_change(a, b, motion: np.ndarray, border: int = 0) -> Change:
    """``spurious_change`` of B against A with B's motion vectors (``motion``: H x W x 4, the
    previous pixel position x, y (pixel centres at + 0.5), depth, covered)."""
    H, W = b.depth.shape
    inner = _inner(H, W, border)
    cov = (b.depth > 0) & inner
    ix = np.floor(np.nan_to_num(motion[..., 0], nan=-1.0))
    iy = np.floor(np.nan_to_num(motion[..., 1], nan=-1.0))
    za = motion[..., 2]
    inside = cov & (motion[..., 3] > 0) & (ix >= 0) & (ix < W) & (iy >= 0) & (iy < H)
    ixc = np.clip(ix, 0, W - 1).astype(np.int64)
    iyc = np.clip(iy, 0, H - 1).astype(np.int64)
    da = a.depth[iyc, ixc]
    tracked = inside & (da > 0) & (a.ids[iyc, ixc] == b.ids) & \
        (np.abs(da - za) <= DEPTH_TOLERANCE * np.maximum(za, 1e-30))
    diff = np.any(b.image != a.image[iyc, ixc], axis=-1)
    naive = np.any(b.image != a.image, axis=-1) & inner
    return Change(spurious=int(np.count_nonzero(tracked & diff)),
                  tracked=int(np.count_nonzero(tracked)), covered=int(np.count_nonzero(cov)),
                  changed=int(np.count_nonzero(naive)), pixels=int(np.count_nonzero(inner)))


def clip_sequence(pipe, params: ChainParams, clip: int, times, framing: str) -> list[Change]:
    """The steps of clip ``clip`` at ``times`` (one Change a step)."""
    out, prev, prev_t = [], None, None
    border = BORDER_BLOCKS * params.pixelate.pixel_size
    for t in times:
        req = RenderRequest(framing=framing, pose=Pose(clip, float(t)), motion=True,
                            previous_pose=Pose(clip, float(prev_t if prev_t is not None
                                                           else t)))
        f = pipe.render(params, req)
        fd = capture(f)
        if prev is not None:
            out.append(motion_change(prev, fd, f.read("motion").astype(np.float64), border))
        prev, prev_t = fd, t
    return out


def animation_rows(models=None, anchors=ANCHORS, setups=SETUPS, fps: float = FPS,
                   progress=None) -> list[dict]:
    """One row per (model, clip, setup, anchor): mean and worst spurious fraction."""
    rows = []
    for path in models if models is not None else animated_models():
        scene = load_scene(path)
        if not scene.animations:
            continue
        with headless_pipeline(scene) as pipe:
            for ci, clip in enumerate(scene.animations):
                times = fps_times(clip, fps, loop=True)
                if len(times) < 2:
                    continue
                for setup, changes, framing in setups:
                    base = ChainParams().apply(changes).set("lighting", Ks=0.0)
                    for anchor in anchors:
                        t0 = time.perf_counter()
                        steps = clip_sequence(pipe, _with_anchor(base, anchor), ci, times,
                                              framing)
                        fr = [c.fraction for c in steps]
                        rows.append(dict(model=Path(path).parent.name, clip=clip.name or
                                         str(ci), setup=setup, anchor=anchor,
                                         frames=len(times), spurious=float(np.mean(fr)),
                                         worst=float(np.max(fr)),
                                         seconds=time.perf_counter() - t0))
                        if progress:
                            progress(rows[-1])
    return rows


def turntable_rows(model=None, directions: int = 8, anchors=ANCHORS, progress=None):
    """The sprite directions' views (orthographic snapped, 64 px, PixelSize 4) each turned
    ``TURN_STEPS`` steps of ``TURN_STEP`` degrees: one row per anchor, the mean over the
    directions."""
    rows = []
    with headless_pipeline(_scene(model)) as pipe:
        for anchor in anchors:
            fr = []
            for k in range(directions):
                p = _with_anchor(ChainParams().apply(SETUPS[0][1]).set("lighting", Ks=0.0),
                                 anchor).set("camera", yaw=35.0 + k * 360.0 / directions)
                frac, _, changes, _ = _turn(pipe, p)
                fr += [c.fraction for c in changes]
            rows.append(dict(anchor=anchor, directions=directions, spurious=float(np.mean(fr)),
                             worst=float(np.max(fr))))
            if progress:
                progress(rows[-1])
    return rows


#: the clips of the per-style rows: a walk, a run, a rig (model folder, clip index)
STYLE_CLIPS = (("lumberjack", 0), ("greenman", 2), ("simple_skin", 0))


def style_rows(styles=None, anchors=("screen", "world", "surface"), progress=None):
    """The shipped styles (``pixelview.styles``) on ``STYLE_CLIPS`` at 320x240, per dither
    anchor (a style that does not dither draws the same whatever the anchor)."""
    rows = []
    paths = {p.parent.name: p for p in animated_models()}
    for folder, ci in STYLE_CLIPS:
        if folder not in paths:
            continue
        scene = load_scene(paths[folder])
        clip = scene.animations[ci]
        times = fps_times(clip, FPS, loop=True)
        with headless_pipeline(scene) as pipe:
            for style in styles or named_styles.names():
                base = named_styles.apply_style(style).apply(SETUPS[1][1]).set("lighting", Ks=0.0)
                for anchor in anchors:
                    steps = clip_sequence(pipe, _with_anchor(base, anchor), ci, times, "view")
                    rows.append(dict(model=folder, clip=clip.name or str(ci), style=style,
                                     anchor=anchor,
                                     spurious=float(np.mean([c.fraction for c in steps]))))
                    if progress:
                        progress(rows[-1])
    return rows


def format_styles(rows: list[dict]) -> str:
    anchors = list(dict.fromkeys(r["anchor"] for r in rows))
    lines = ["| model | clip | style | " + " | ".join(anchors) + " |",
             "|---|---|---|" + "---:|" * len(anchors)]
    keys = list(dict.fromkeys((r["model"], r["clip"], r["style"]) for r in rows))
    for m, c, st in keys:
        v = {r["anchor"]: r["spurious"] for r in rows
             if (r["model"], r["clip"], r["style"]) == (m, c, st)}
        lines.append(f"| {m} | {c} | {st} | " + " | ".join(_pct(v[a]) for a in anchors) + " |")
    return "\n".join(lines)


def translation_rows(model=None, shifts=(1.0, 0.5, 0.25), anchors=ANCHORS, progress=None):
    """The whole model moved rigidly along the view's right axis by ``shifts`` blocks (the
    snapped orthographic camera of the camera rows, 320x200): what the anchors do when the body
    moves by whole blocks and by fractions of one (one row per anchor and shift)."""
    scene = _scene(model)
    rows = []
    with headless_pipeline(scene) as pipe:
        sg = pipe.scene
        for anchor in anchors:
            for shift in shifts:
                p = _with_anchor(bench_params((320, 200), "orthographic", True, "screen"),
                                 anchor)
                sg.pose(list(scene.items), rest=True)
                a = pipe.render(p, SPHERE)
                fa, cam = capture(a), a.camera
                m = np.eye(4)
                m[:3, 3] = cam.right * cam.block_world * shift
                sg.pose([dataclasses.replace(it, transform=m @ it.transform)
                         for it in scene.items])
                b = pipe.render(p, SPHERE.replace(motion=True, previous_pose=Pose()))
                ch = motion_change(fa, capture(b), b.read("motion").astype(np.float64),
                                   BORDER_BLOCKS * p.pixelate.pixel_size)
                rows.append(dict(anchor=anchor, shift=shift, spurious=ch.fraction))
                if progress:
                    progress(rows[-1])
        sg.pose(list(scene.items), rest=True)
    return rows


def format_translation(rows: list[dict]) -> str:
    shifts = sorted({r["shift"] for r in rows}, reverse=True)
    lines = ["| dither anchor | " + " | ".join(f"moved {s:g} block" for s in shifts) + " |",
             "|---|" + "---:|" * len(shifts)]
    for a in dict.fromkeys(r["anchor"] for r in rows):
        v = {r["shift"]: r["spurious"] for r in rows if r["anchor"] == a}
        lines.append(f"| {a} | " + " | ".join(_pct(v[s]) for s in shifts) + " |")
    return "\n".join(lines)


def _with_anchor(p: ChainParams, anchor: str) -> ChainParams:
    """``p`` with dither anchor ``anchor`` ('none': no dither)."""
    if anchor == "none":
        return p.set("dither", mode="none")
    return p.set("dither", anchor=anchor)


def _turn(pipe, p):
    """One direction's turntable: ``TURN_STEPS`` steps of ``TURN_STEP`` degrees (the camera
    rows' orbit, at this step)."""
    step = stability.ORBIT_STEP
    stability.ORBIT_STEP = TURN_STEP
    try:
        return run_sequence(pipe, p, "orbit", TURN_STEPS + 1)
    finally:
        stability.ORBIT_STEP = step


def goals(rows: list[dict]) -> list[dict]:
    """Per (model, clip, setup): the surface anchor's spurious change against a third of the
    world anchor's and against the screen anchor's."""
    by = {}
    for r in rows:
        by.setdefault((r["model"], r["clip"], r["setup"]), {})[r["anchor"]] = r["spurious"]
    out = []
    for (m, c, s), v in by.items():
        if {"screen", "world", "surface"} <= set(v):
            out.append(dict(model=m, clip=c, setup=s, **v,
                            third=v["surface"] <= v["world"] / 3.0 + 1e-12,
                            screen_ok=v["surface"] <= v["screen"] + 1e-12))
    return out


def _pct(x: float) -> str:
    return f"{100 * x:.2f} %" if math.isfinite(x) else "n/a"


def format_animation(rows: list[dict]) -> str:
    """The animation table: one line per (model, clip, setup), the anchors side by side, and
    the goal checks (surface <= world / 3, surface <= screen)."""
    lines = ["| model | clip | setup | frames | no dither | screen | world | surface | "
             "surface <= world / 3 | surface <= screen |",
             "|---|---|---|---:|---:|---:|---:|---:|:---:|:---:|"]
    frames = {(r["model"], r["clip"], r["setup"]): r["frames"] for r in rows}
    for g in goals(rows):
        key = (g["model"], g["clip"], g["setup"])
        lines.append(f"| {g['model']} | {g['clip']} | {g['setup']} | {frames[key]} | "
                     f"{_pct(g.get('none', float('nan')))} | {_pct(g['screen'])} | "
                     f"{_pct(g['world'])} | {_pct(g['surface'])} | "
                     f"{'yes' if g['third'] else 'no'} | {'yes' if g['screen_ok'] else 'no'} |")
    return "\n".join(lines)


def format_turntable(rows: list[dict]) -> str:
    lines = ["| dither anchor | directions | spurious (mean) | spurious (worst step) |",
             "|---|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['anchor']} | {r['directions']} | {_pct(r['spurious'])} | "
                     f"{_pct(r['worst'])} |")
    return "\n".join(lines)


def summary(rows: list[dict]) -> dict:
    """How many (clip, setup) cases meet each goal, and the mean of each anchor."""
    g = goals(rows)
    mean = {a: float(np.mean([r["spurious"] for r in rows if r["anchor"] == a]))
            for a in ANCHORS if any(r["anchor"] == a for r in rows)}
    return dict(cases=len(g), third=sum(x["third"] for x in g),
                screen=sum(x["screen_ok"] for x in g), mean=mean)


def command(args) -> int:
    """``pixelview bench stability --animation``: print the animation and turntable tables;
    ``-o FILE`` writes them as a Markdown report."""
    t0 = time.perf_counter()
    models = [Path(args.model)] if args.model else animated_models()

    def progress(r):
        print(f"  {r['model']:28s} {r['clip'][:20]:20s} {r['setup']:8s} {r['anchor']:8s} "
              f"{100 * r['spurious']:7.3f} %  ({r['seconds']:.1f} s)", file=sys.stderr,
              flush=True)

    rows = animation_rows(models, progress=progress)
    turn = turntable_rows(None, progress=lambda r: print(f"  turntable {r['anchor']:8s} "
                                                         f"{100 * r['spurious']:7.3f} %",
                                                         file=sys.stderr, flush=True))
    moved = translation_rows(None, progress=lambda r: print(
        f"  moved {r['shift']:g} block {r['anchor']:8s} {100 * r['spurious']:7.3f} %",
        file=sys.stderr, flush=True))
    styled = style_rows(progress=lambda r: print(
        f"  style {r['style']:8s} {r['model']:12s} {r['anchor']:8s} "
        f"{100 * r['spurious']:7.3f} %", file=sys.stderr, flush=True))
    text = report(rows, turn, moved, time.perf_counter() - t0, styled)
    print(text)
    if args.output:
        Path(args.output).write_text(text + "\n")
    return 0


def report(rows, turn, moved, seconds: float, styled=()) -> str:
    s = summary(rows)
    mean = s["mean"]
    return "\n".join([
        "# Pixel stability in motion: animation clips and turntables",
        "",
        "Produced by `pixelview bench stability --animation -o docs/stability_animation.md` "
        f"({seconds:.0f} s on Mesa llvmpipe). Method: `pixelview/bench/stability_motion.py` "
        "(module docstring): the camera rows' spurious change (docs/stability.md) with each "
        "pixel carried back to the previous frame by its motion vector (docs/algorithm.md, "
        "\"Motion vectors\"): same object, depth within 1 %, border blocks left out; mean over "
        f"the steps of each clip at {FPS:g} fps. `64 px`: orthographic snapped camera, 64 x 64 "
        "pixel-art pixels (256 x 256, PixelSize 4), the clip framed by its sphere; `320x240`: "
        "the default perspective camera, PixelSize 4, framed by the clip's bounds. Lighting "
        "diffuse only. `no dither` = plain quantisation: what the block grid's resampling of "
        "a moving surface changes whatever the dither does.",
        "",
        f"Goals (issue 24): surface <= world / 3 in {s['third']} of {s['cases']} clip x setup "
        f"cases; surface <= screen in {s['screen']} of {s['cases']}. Means over all cases: "
        + ", ".join(f"{a} {100 * v:.2f} %" for a, v in mean.items()) + ".",
        "",
        format_animation(rows),
        "",
        f"## Turntable (the bundled scene, the 8 sprite directions' views, 64 px, each turned "
        f"{TURN_STEPS} steps of {TURN_STEP:g} degree)",
        "",
        format_turntable(turn),
        "",
        "## A rigid move by whole blocks and by fractions of a block (the bundled scene, "
        "orthographic snapped camera, 320x200, every node moved along the view's right axis)",
        "",
        format_translation(moved),
        "",
        "## Per style (the shipped styles on a walk, a run and a rig, 320x240)",
        "",
        format_styles(styled) if styled else "(not run)",
    ])
