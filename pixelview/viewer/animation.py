"""The viewer's Animation section (docs/animation.md, "In the viewer"): clip list, play / pause
(Space), speed, loop, a time slider to scrub, one frame back / forward (, and .).

A model with clips starts playing its first one. The player owns the clip and the time; each
frame it poses the pipeline's scene when they changed (joint and weight textures only: no
vertex upload), and the pipeline frames the clip's bounds over its whole duration, so the
camera holds still while it plays.
"""

from __future__ import annotations

from imgui_bundle import imgui

#: one frame step (, and .): the sprite default of 12 fps would skip most of a 30 fps clip
STEP_S = 1.0 / 30.0
HEIGHT = 170.0


class AnimationPlayer:
    def __init__(self) -> None:
        self.names: list[str] = []
        self.durations: list[float] = []
        self.clip: int | None = None
        self.time = 0.0
        self.playing = False
        self.speed = 1.0
        self.loop = True
        self._posed = None            # the (clip, time) the pipeline shows
        self.rect = (0.0, 0.0, 0.0, 0.0)

    def reset(self, scene, prefer: str | None = None) -> None:
        """A new model: its clips, the first one (or ``prefer``, a name or an index, if the
        model has it) playing from 0."""
        anims = getattr(scene, "animations", []) or []
        self.names = [a.name for a in anims]
        self.durations = [float(a.duration) for a in anims]
        self.clip = 0 if anims else None
        if prefer is not None and prefer in self.names:
            self.clip = self.names.index(prefer)
        elif prefer is not None and prefer.isdigit() and int(prefer) < len(anims):
            self.clip = int(prefer)
        self.time = 0.0
        self.playing = bool(anims)
        self._posed = None

    @property
    def duration(self) -> float:
        return self.durations[self.clip] if self.clip is not None else 0.0

    def _wrap(self, t: float) -> float:
        d = self.duration
        if d <= 0:
            return 0.0
        if self.loop:
            return t % d
        if t >= d:
            self.playing = False
        return min(max(t, 0.0), d)

    def advance(self, dt: float) -> None:
        if self.playing and self.clip is not None:
            self.time = self._wrap(self.time + dt * self.speed)

    def toggle(self) -> None:
        if self.clip is None:
            return
        if not self.playing and not self.loop and self.time >= self.duration:
            self.time = 0.0                 # played once to its end: play again
        self.playing = not self.playing

    def step(self, frames: int) -> None:
        """Pause and move ``frames`` steps of :data:`STEP_S`."""
        if self.clip is None:
            return
        self.playing = False
        k = round(self.time / STEP_S) + frames
        d = self.duration
        t = k * STEP_S
        self.time = t % d if self.loop and d > 0 else min(max(t, 0.0), d)

    def select(self, clip: int | None) -> None:
        self.clip = clip
        self.time = 0.0

    def apply(self, pipeline) -> None:
        """Pose ``pipeline``'s scene at the player's clip and time, if they changed."""
        key = (self.clip, round(self.time, 9), id(pipeline.scene))
        if pipeline.scene is None or key == self._posed:
            return
        pipeline.set_pose(self.clip, self.time)
        self._posed = key

    def draw(self, x: float, y: float, width: float) -> None:
        """The section, a window at (x, y) from its bottom-left corner."""
        if not self.names:
            return
        imgui.set_next_window_pos((x, y), imgui.Cond_.always, (0.0, 1.0))
        imgui.set_next_window_size((width, HEIGHT), imgui.Cond_.always)
        flags = (imgui.WindowFlags_.no_collapse | imgui.WindowFlags_.no_resize
                 | imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_saved_settings)
        if imgui.begin("Animation", None, flags)[0]:
            p = imgui.get_window_pos()
            s = imgui.get_window_size()
            self.rect = (p.x, p.y, p.x + s.x, p.y + s.y)
            current = self.names[self.clip] if self.clip is not None else "(rest pose)"
            if imgui.begin_combo("clip", current):
                for i, n in enumerate(self.names):
                    if imgui.selectable(f"{i}: {n}", i == self.clip)[0]:
                        self.select(i)
                imgui.end_combo()
            if imgui.button("Pause" if self.playing else "Play"):
                self.toggle()
            imgui.same_line()
            if imgui.button("<"):
                self.step(-1)
            imgui.same_line()
            if imgui.button(">"):
                self.step(1)
            imgui.same_line()
            self.loop = imgui.checkbox("loop", self.loop)[1]
            changed, t = imgui.slider_float("time", self.time, 0.0, max(self.duration, 1e-6),
                                            "%.3f s")
            if changed:
                self.playing = False
                self.time = min(max(t, 0.0), self.duration)
            self.speed = imgui.slider_float("speed", self.speed, 0.05, 4.0, "%.2fx",
                                            imgui.SliderFlags_.logarithmic)[1]
            imgui.text_disabled("Space play/pause   , . one frame")
        imgui.end()

    def state(self) -> dict:
        return {"clips": list(self.names), "clip": self.clip, "time": self.time,
                "playing": self.playing, "speed": self.speed, "loop": self.loop,
                "posed": self._posed is not None and self._posed[:2] == (
                    self.clip, round(self.time, 9)),
                "rect": list(self.rect)}
