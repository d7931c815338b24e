"""``pixelview bench stability --causes``: what the spurious change of an animation clip is
made of (docs/stability_animation.md, "Causes"), and what the surface texels
(``pixelate.grid`` 'surface', pixelview/chain/texels.py) leave of it.

On a few clips of the shared animated models (``CLIPS``; 320x240, the default perspective
camera framed by the clip's bounds, PixelSize 4, lighting diffuse only: the animation rows'
``320x240`` setup), the animation metric (``stability_motion.motion_change``: each pixel carried
back by its motion vector) under chains that each remove one cause (``VARIANTS``):

- the dither: the paper's chain (screen anchor) and the model anchor against no dither;
- the outlines and their edges: no dither against no dither without outlines (edge none);
- the shading: no dither, no outlines against the same with flat light (no diffuse, ambient
  only: every surface shows its albedo, so a turning normal changes nothing);
- the block grid's resampling: the flat-lit chain against the same per pixel (PixelSize 1:
  what is left there is the metric's own floor, a pixel carried to the nearest pixel centre
  of the previous frame shows a point up to half a pixel away, which on a textured surface
  differs);
- and the surface texels, with and without the dither.
"""

from __future__ import annotations

import sys
import time
import numpy as np

from ..params import ChainParams
from ..chain.pipeline import headless_pipeline
from ..scene.animation import fps_times
from ..scene.readers.load import load_scene
from .stability_motion import FPS, SETUPS, animated_models, clip_sequence

#: (model folder, clip name) of the breakdown: a walk, a run, a skinned rig, a morph
CLIPS = (("lumberjack", "Walk"), ("greenman", "2_move"), ("RiggedSimple", None),
         ("blender_morphed_cube", "KeyAction"))

_FLAT = {"lighting": {"I": 0.0, "ambient": 1.0}}
_PLAIN = {"dither": {"mode": "none"}}
_BARE = {"dither": {"mode": "none"}, "pixelate": {"outline": False}, "edge": {"source": "none"}}
VARIANTS = (
    ("paper chain, screen anchor", {}),
    ("model anchor (surface)", {"dither": {"anchor": "surface"}}),
    ("no dither", _PLAIN),
    ("no dither, no outlines", _BARE),
    ("... flat light", {**_BARE, **_FLAT}),
    ("... flat light, per pixel (PixelSize 1)", {**_BARE, **_FLAT,
                                                  "pixelate": {"outline": False,
                                                               "pixel_size": 1}}),
    ("surface texels", {"pixelate": {"grid": "surface"}}),
    ("surface texels, no dither", {"pixelate": {"grid": "surface"}, "dither": {"mode": "none"}}),
)


def _merge(a: dict, b: dict) -> dict:
    out = {k: dict(v) for k, v in a.items()}
    for k, v in b.items():
        out.setdefault(k, {}).update(v)
    return out


def cause_rows(clips=CLIPS, variants=VARIANTS, fps: float = FPS, progress=None) -> list:
    """One row per (clip, variant): the mean spurious fraction over the clip's steps."""
    setup = dict((name, (ch, fr)) for name, ch, fr in SETUPS)["320x240"]
    paths = {p.parent.name: p for p in animated_models()}
    rows = []
    for model, clip_name in clips:
        if model not in paths:
            continue
        scene = load_scene(paths[model])
        names = [a.name for a in scene.animations]
        ci = names.index(clip_name) if clip_name in names else 0
        times = fps_times(scene.animations[ci], fps, loop=True)
        base = ChainParams().apply(setup[0]).set("lighting", Ks=0.0)
        with headless_pipeline(scene) as pipe:
            for label, changes in variants:
                t0 = time.perf_counter()
                p = base.apply(_merge({}, changes))
                steps = clip_sequence(pipe, p, ci, times, setup[1])
                rows.append(dict(model=model, clip=names[ci] or str(ci), variant=label,
                                 frames=len(times),
                                 spurious=float(np.mean([c.fraction for c in steps])),
                                 seconds=time.perf_counter() - t0))
                if progress:
                    progress(rows[-1])
    return rows


def format_causes(rows: list) -> str:
    """A table: one row per clip, one column per variant."""
    labels = list(dict.fromkeys(r["variant"] for r in rows))
    clips = list(dict.fromkeys((r["model"], r["clip"]) for r in rows))
    val = {(r["model"], r["clip"], r["variant"]): r["spurious"] for r in rows}
    out = ["| model | clip | " + " | ".join(labels) + " |",
           "|---|---|" + "---:|" * len(labels)]
    for m, c in clips:
        out.append(f"| {m} | {c} | " + " | ".join(
            f"{100 * val[(m, c, lab)]:.2f} %" if (m, c, lab) in val else "" for lab in labels)
            + " |")
    if clips:
        out.append("| **mean** | | " + " | ".join(
            f"**{100 * np.mean([val[(m, c, lab)] for m, c in clips]):.2f} %**"
            for lab in labels) + " |")
    return "\n".join(out)


def command(args) -> int:
    """``pixelview bench stability --causes``: the table on stdout."""
    t0 = time.perf_counter()
    rows = cause_rows(progress=lambda r: print(
        f"  {r['model']:22s} {r['clip']:14s} {r['variant']:42s} {100 * r['spurious']:6.2f} % "
        f"({r['seconds']:.1f} s)", file=sys.stderr, flush=True))
    print(format_causes(rows))
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0

