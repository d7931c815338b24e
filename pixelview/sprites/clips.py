"""Which animation frames a sprite sheet renders (docs/animation.md, "Sprite sheets").

- Clips by name, index or ``all`` (``sprites.clips``; empty: the one ``sprites.animation``
  names, -1 or ``none``: stills). An unknown name is a one-line error listing the clips.
- Times: ``sprites.fps > 0`` gives stepped frames at ``k / fps``, ``round(duration x fps)`` of
  them; a looping clip does not repeat its first frame at the end, a clip played once ends on
  its last key. ``fps = 0``: ``sprites.frames`` evenly over one loop (the earlier behaviour).
- Per-frame times: each frame lasts from its time to the next frame's (the last: to the clip's
  end, or one frame for a clip played once); a still lasts ``sprites.frame_ms``. The files
  store durations in their own units from these times (``export.sheet.ticks``), so a tag's
  running sum of durations is the clip's time at every frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParamError
from ..scene.animation import fps_times, frame_times
from ..scene.readers.limits import default


@dataclass(frozen=True)
class ClipPlan:
    """One clip of a sheet: ``index`` into ``scene.animations`` (None: a still), its name, the
    times rendered and when each frame ends (s, from the clip's start)."""

    index: int | None
    name: str
    times: tuple
    ends: tuple

    @property
    def frames(self) -> int:
        return len(self.times)


def select_clips(animations: list, clips: str, animation: int) -> list:
    """Indices into ``animations`` (empty: stills)."""
    spec = clips.strip()
    if not spec:
        return [animation] if 0 <= animation < len(animations) else []
    if spec.lower() == "none":
        return []
    if spec.lower() == "all":
        return list(range(len(animations)))
    names = [a.name for a in animations]
    out = []
    for tok in (t.strip() for t in spec.split(",")):
        if not tok:
            continue
        if tok in names:
            out.append(names.index(tok))
        elif tok.lstrip("-").isdigit() and 0 <= int(tok) < len(animations):
            out.append(int(tok))
        else:
            have = ", ".join(f"{i}: {n}" for i, n in enumerate(names)) or "none"
            raise ParamError(f"sprites.clips: no clip {tok!r} in the model (clips: {have})")
    return list(dict.fromkeys(out))


def clip_frames(a, sp) -> int:
    """How many frames ``plan_clips`` gives clip ``a`` (counted, not made)."""
    if a.duration <= 0:
        return 1
    if sp.fps > 0:
        n = max(1, int(round(min(a.duration * sp.fps, 2.0**62))))
        return n if sp.loop or n == 1 else n + 1
    return max(1, sp.frames)


def plan_clips(animations: list, sp, limits=None) -> list:
    """The :class:`ClipPlan` list of a sheet with sprite parameters ``sp``; one still when
    the model plays nothing. More frames in all than ``limits.sheet_frames`` (default:
    ``scene.limits``'): a ParamError before any time is made."""
    idx = select_clips(animations, sp.clips, sp.animation)
    if not idx:
        return [ClipPlan(None, "", (0.0,), (sp.frame_ms / 1000.0,))]
    counts = {i: clip_frames(animations[i], sp) for i in idx}
    total = sum(counts.values())
    big = max(counts, key=counts.get)
    msg = (limits or default()).over(
        "sheet_frames", total, f"sprites: {total:,} frames to render (the longest clip, "
        f"'{animations[big].name}', lasts {animations[big].duration:.6g} s)")
    if msg:
        raise ParamError(msg)
    plans = []
    for i in idx:
        a = animations[i]
        if a.duration <= 0:                      # a pose, not a motion: one frame
            times, ends = np.zeros(1), np.array([sp.frame_ms / 1000.0])
        elif sp.fps > 0:
            times = fps_times(a, sp.fps, sp.loop)
            ends = np.append(times[1:], a.duration if sp.loop else times[-1] + 1.0 / sp.fps)
        else:
            times = frame_times(a, sp.frames)
            ends = (np.arange(len(times)) + 1) * (a.duration / len(times))
        plans.append(ClipPlan(i, a.name, tuple(float(t) for t in times),
                              tuple(float(t) for t in ends)))
    return plans


def frame_clips(pipe, clips: list, in_place: bool) -> list:
    """Frame the union of the clips' bounds for the whole sheet (every frame of every clip and
    direction at one scale and centre: with the snapped camera the model's origin stays on the
    block grid); warnings for clips that move nothing visible."""
    if pipe.scene is None or clips[0].index is None:
        return []
    warnings, boxes = [], []
    radius = pipe.scene.radius
    for c in clips:
        box, moved = pipe.clip_bounds(c.index, in_place)
        boxes.append(box)
        if moved <= 1e-6 * radius and c.frames > 1:
            warnings.append(f"clip '{c.name}' moves nothing visible: its {c.frames} frames are "
                            "the same picture")
    b = np.array(boxes)
    pipe.scene.frame(np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)]))
    return warnings
