"""One rendered frame: the textures of the stages it ran, the plan and request behind it, timings
and statistics. Its textures stay valid until the pipeline's next call."""

from __future__ import annotations

from dataclasses import dataclass, field

import moderngl
import numpy as np

from .gpu.context import GPU
from .plan import ChainPlan
from .request import DEFAULT, RenderRequest
from .scene.camera import Camera
from .scene.lights import Lights


@dataclass
class Frame:
    """One rendered frame: the stage textures (valid until the next render), timings, stats."""

    size: tuple[int, int]
    pixel_size: int
    textures: dict = field(default_factory=dict)   # stage name -> (texture, passes.outputs.Output)
    timings: dict = field(default_factory=dict)    # ms per pass, CPU wall around ctx.finish()
    triangles: int = 0
    lights: int = 0
    camera: Camera | None = None
    light_set: Lights | None = None
    gpu: GPU | None = None
    palette: np.ndarray | None = None   # the palette the dither used (n x 3 sRGB), if any
    plan: ChainPlan | None = None       # what ran (plan.chain_plan)
    request: RenderRequest = DEFAULT    # what the caller asked for

    @property
    def display_shift(self) -> tuple[float, float]:
        """Render pixels (x right, y down) to shift the image by when showing it: the sub-block
        remainder of a snapped camera (0, 0 otherwise)."""
        if self.camera is None or not self.camera.snapped:
            return (0.0, 0.0)
        return self.camera.display_shift(self.pixel_size)

    @property
    def final(self) -> moderngl.Texture:
        return self.textures["final"][0]

    def keep(self, output, texture) -> None:
        """Record ``texture`` as the stage ``output`` (a passes.outputs.Output) of this frame."""
        self.textures[output.name] = (texture, output)

    def stage_range(self, name: str) -> tuple[float, float]:
        """The values of stage ``name`` that a stage view maps to black and white."""
        if name == "depth" and self.camera is not None:
            return (self.camera.far, self.camera.near)     # near is bright
        if name in self.textures:
            return tuple(self.textures[name][1].range)
        return (0.0, 1.0)

    def stage_channel(self, name: str) -> int:
        """The channel of ``stage_texture(name)`` that holds the stage (-1: all of them)."""
        return self.textures[name][1].channel if name in self.textures else -1

    def final_rgba8(self) -> np.ndarray:
        """The final image as H x W x 4 uint8 (sRGB, row 0 = top): what a PNG holds."""
        return np.rint(self.read("final") * 255.0).astype(np.uint8)

    @property
    def stages(self) -> tuple[str, ...]:
        return tuple(self.textures)

    def stage_texture(self, name: str) -> moderngl.Texture:
        if name not in self.textures:
            raise KeyError(f"stage {name!r} did not run in this frame "
                           f"(ran: {', '.join(self.textures)})")
        return self.textures[name][0]

    def read(self, name: str) -> np.ndarray:
        """The stage as float32, y-down, in the units of docs/algorithm.md."""
        tex, reader = self.textures[name] if name in self.textures else (None, None)
        if tex is None:
            raise KeyError(f"stage {name!r} did not run in this frame "
                           f"(ran: {', '.join(self.textures)})")
        if self.gpu is None:
            return reader(tex)
        with self.gpu.activate():
            return reader(tex)
