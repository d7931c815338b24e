"""What a sprite sheet says about frames that show nothing (issue 23 item 3).

``render`` warns when its frame is only background (:mod:`.visibility`); a sheet renders many
frames, and a hostile file (all inverse bind matrices zero, a joint scaled by 0 or 1e30, morph
deltas or weights of 1e30) gave a fully transparent sheet with exit 0 and no word. Here:

- a **degenerate pose**, per mesh and clip: the mesh's posed vertices (the CPU deformation of
  :func:`.scene.animation.deform`, once per clip frame, not per view) are non-finite, beyond
  :data:`~.scene.mesh.MAX_COORDINATE`, or collapsed to nothing (their extent under 1e-9 of the
  mesh's rest extent). One line names the mesh, the clip, how many of its frames and the first
  one (frame number and time);
- **empty frames**: a frame that is background in every view; when every frame of the sheet
  is, one line says the sheet shows nothing of the model.
"""

from __future__ import annotations

import numpy as np

from ..scene.animation import Poser, deform
from ..scene.mesh import MAX_COORDINATE

#: a posed mesh whose extent is below this fraction of its rest extent has collapsed
COLLAPSED = 1e-9


def pose_problem(item, rest_extent: float) -> tuple[str, str] | None:
    """Why the posed ``item`` shows nothing, as (what, detail) (None: it can show)."""
    with np.errstate(all="ignore"):
        p = deform(item)
        if not np.isfinite(p).all():
            return "posed to non-finite positions", ""
        big = float(np.abs(p).max()) if p.size else 0.0
        if big > MAX_COORDINATE:
            return ("posed beyond the coordinate range",
                    f"; |x| up to {big:.3g} there, the limit {MAX_COORDINATE:.0e}")
        extent = float(np.max(p.max(axis=0) - p.min(axis=0))) if p.size else 0.0
    if extent <= COLLAPSED * rest_extent:
        return "pose collapsed to nothing", ""
    return None


class SheetCheck:
    """Collects, while a sheet renders, the degenerate poses and the empty frames; ``warnings``
    says what it found."""

    def __init__(self, scene) -> None:
        self.scene = scene
        self.poser = Poser(scene) if scene is not None else None     # the sheet's poses
        self.rest = {id(it): float(np.max(it.positions.max(axis=0) - it.positions.min(axis=0)))
                     for it in (scene.items if scene is not None else []) if it.deforms
                     and it.positions.size}
        self.poses: dict = {}        # (clip index, frame) -> {item name: problem}
        self.seen: dict = {}         # (clip name, frame, t) -> any view drew something
        self.names: dict = {}        # clip index -> clip name

    def frame(self, clip, fr: int, t: float, in_place: bool) -> None:
        """After the pose of ``clip`` frame ``fr`` (time ``t``): its meshes' problems (once per
        frame: the views share the pose)."""
        key = (clip.index, fr)
        if key in self.poses or self.scene is None or not self.rest:
            return
        self.names[clip.index] = clip.name
        posed = self.poser.pose(clip.index, t, in_place=in_place, bounds=False)
        found = {}
        for rest, it in zip(self.scene.items, posed.items):
            if id(rest) in self.rest:
                why = pose_problem(it, self.rest[id(rest)])
                if why:
                    found.setdefault(it.name, why)
        self.poses[key] = found

    def cell(self, clip, fr: int, t: float, image: np.ndarray) -> None:
        """A rendered cell (RGBA, alpha 0 = background) of ``clip`` frame ``fr``."""
        key = (clip.name, fr, t)
        self.seen[key] = self.seen.get(key, False) or bool(image[..., 3].any())

    def warnings(self, clips) -> list:
        out = []
        for c in clips:
            frames = [fr for fr in range(c.frames) if (c.index, fr) in self.poses]
            byname: dict = {}
            for fr in frames:
                for name, (what, detail) in self.poses[(c.index, fr)].items():
                    byname.setdefault((name, what), (detail, []))[1].append(fr)
            for (name, what), (detail, hit) in byname.items():
                where = f"clip '{c.name}'" if c.name else "the rest pose"
                out.append(f"mesh '{name}': {what} in {len(hit)} of {c.frames} frames of "
                           f"{where} (first: frame {hit[0]}, t = {c.times[hit[0]]:.4g} s{detail})")
        if self.seen and not any(self.seen.values()):
            out.append(f"the sheet shows nothing of the model: all {len(self.seen)} frames are "
                       "only background in every view; check the camera parameters or the file")
        return out
