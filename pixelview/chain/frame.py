"""One rendered frame: the textures of the stages it ran, the plan and request behind it, timings
and statistics. Its textures stay valid until the pipeline's next call."""

from __future__ import annotations

from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..color import to_codes
from ..gpu.context import GPU, read_texture
from .plan import ChainPlan
from .request import DEFAULT, RenderRequest
from ..scene.camera import Camera
from ..scene.lights import Lights


@dataclass
class Frame:
    """One rendered frame: the stage textures (valid until the next render), timings, stats."""

    size: tuple[int, int]
    pixel_size: int
    textures: dict = field(default_factory=dict)   # stage name -> (texture, passes.outputs.Output)
    timings: dict = field(default_factory=dict)    # ms per pass, CPU wall around ctx.finish()
    triangles: int = 0
    triangles_drawn: int = 0   # after the levels of detail (= triangles without them)
    lights: int = 0
    lights_shaded: int = 0     # the lights that reached the shader (passes.lighting.reaching_lights)
    camera: Camera | None = None
    light_set: Lights | None = None
    gpu: GPU | None = None
    palette: np.ndarray | None = None   # the palette the dither used (n x 3 sRGB), if any
    plan: ChainPlan | None = None       # what ran (plan.chain_plan)
    request: RenderRequest = DEFAULT    # what the caller asked for
    # the W x H upscale, when the request left it to be drawn on demand (``present="blocks"``):
    # the texture is made by the GPU pass the first time something asks for it; a read comes
    # from the block image, upscaled on the CPU (docs/performance.md, the path to the screen)
    upscale: object = None
    upscale_output: object = None
    # a sprite atlas page (pixelview/sprites/atlas.py): its tiles' pitch in pixels, where the stages
    # that round a position do it within the tile; (0, 0): a frame of its own
    tile: tuple = (0, 0)
    tile_frame: tuple = (0, 0)       # and the frame size of each tile, in pixels

    def defer(self, output, make) -> None:
        """Stage ``output`` (the final image) is made by ``make()`` when first asked for."""
        self.upscale, self.upscale_output = make, output

    def _materialise(self, name: str) -> None:
        if name == "final" and "final" not in self.textures and self.upscale is not None:
            if self.gpu is None:
                self.textures["final"] = (self.upscale(), self.upscale_output)
            else:
                with self.gpu.activate():
                    self.textures["final"] = (self.upscale(), self.upscale_output)

    @property
    def display_shift(self) -> tuple[float, float]:
        """Render pixels (x right, y down) to shift the image by when showing it: the sub-block
        remainder of a snapped camera (0, 0 otherwise)."""
        if self.camera is None or not self.camera.snapped:
            return (0.0, 0.0)
        return self.camera.display_shift(self.pixel_size)

    @property
    def final(self) -> moderngl.Texture:
        self._materialise("final")
        return self.textures["final"][0]

    @property
    def presents_blocks(self) -> bool:
        """True when the final image exists as its block image only (the W x H one is made on
        demand): a viewer draws ``final_blocks`` with ``final_crop`` instead."""
        return "final" not in self.textures and self.upscale is not None

    @property
    def final_crop(self) -> tuple[float, float]:
        """The part of ``final_blocks`` (from its top-left) that the W x H final image covers:
        the block grid is ceil(W/P) x ceil(H/P) (partial blocks at the right and bottom)."""
        bw, bh = self.textures["final_blocks"][0].size
        P = self.pixel_size
        return (self.size[0] / (bw * P), self.size[1] / (bh * P))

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
        if self.presents_blocks:     # the 8-bit block codes, repeated: no float round trip
            return self._repeat_blocks(self.textures["final_blocks"][0], raw=True)
        return to_codes(self.read("final"))

    @property
    def stages(self) -> tuple[str, ...]:
        return tuple(self.textures) + (("final",) if self.presents_blocks else ())

    def stage_texture(self, name: str) -> moderngl.Texture:
        self._materialise(name)
        if name not in self.textures:
            raise KeyError(f"stage {name!r} did not run in this frame "
                           f"(ran: {', '.join(self.textures)})")
        return self.textures[name][0]

    def read(self, name: str) -> np.ndarray:
        """The stage as float32, y-down, in the units of docs/algorithm.md."""
        if name == "final" and self.presents_blocks:
            return self._final_on_cpu()
        tex, reader = self.textures[name] if name in self.textures else (None, None)
        if tex is None:
            raise KeyError(f"stage {name!r} did not run in this frame "
                           f"(ran: {', '.join(self.textures)})")
        if self.gpu is None:
            return reader(tex)
        with self.gpu.activate():
            return reader(tex)

    def _final_on_cpu(self) -> np.ndarray:
        """The W x H final image from the block image: read back 1/P^2 of the pixels, repeat
        each block P x P times (the same bytes as the upscale pass: both nearest, both 8-bit)."""
        return self._repeat_blocks(self.textures["final_blocks"][0], raw=False)

    def _repeat_blocks(self, tex, raw: bool) -> np.ndarray:
        if self.gpu is None:
            a = read_texture(tex)
        else:
            with self.gpu.activate():
                a = read_texture(tex)
        blocks = a if raw else a.astype(np.float32) / 255.0
        P = self.pixel_size
        w, h = self.size
        bh, bw, c = blocks.shape
        big = np.broadcast_to(blocks[:, None, :, None, :], (bh, P, bw, P, c))
        return big.reshape(bh * P, bw * P, c)[:h, :w]
