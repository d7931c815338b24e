"""The executor: one loop that hands each typed step of a plan (pixelview/chain/steps.py) to the
pass that runs it, ``runner.run(step, ctx)``, with one ``StageContext`` for the whole frame.

The context holds what the stages share: the frame being filled, the parameters, plan and
request, the camera and the lights, the scene and its level-of-detail view, the per-object
binding, the coverage region, and the stage textures by name (``ctx.textures``). A pass reads
its inputs from there by stage name and writes its outputs back (``ctx.keep`` also records
them on the frame, ``ctx.put`` only for the passes after it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .frame import Frame
from ..params import ChainParams
from .plan import ChainPlan
from .request import RenderRequest


@dataclass
class StageContext:
    """What the steps of one frame read and write (see the module docstring)."""

    frame: Frame
    params: ChainParams
    plan: ChainPlan
    request: RenderRequest
    outputs: dict                       # stage name -> passes.outputs.Output (Pipeline.outputs)
    tick: Callable[[str], None] = lambda name: None
    camera: object = None               # scene.camera.Camera (None for an image)
    lights: object = None               # the lights that reach the shader (scene.lights.Lights)
    scene: object = None                # passes.scene_gpu.SceneGPU (None: no model)
    lod: object = None                  # the level-of-detail view (None: the full meshes)
    image: np.ndarray | None = None     # an image to upload (None: the one uploaded before)
    object_table: object = None         # the per-object settings' texture (ObjectTable)
    object_palettes: tuple = ()         # the object palettes in use (ObjectTable.palettes)
    objects: object = None              # passes.objects.ObjectBinding, after the G-buffer
    gbuffer: object = None              # the G-buffer pass that ran (its textures)
    region: object = None               # passes.coverage.Region: the tiles that may be shaded
    palette: np.ndarray | None = None   # the frame's fitted palette ('auto')
    palette_size: int = 0               # colours of the dither's palette texture ('palette')
    motion: tuple | None = None         # (previous items, previous Camera): motion vectors
    textures: dict = field(default_factory=dict)   # stage name -> texture

    @property
    def size(self) -> tuple[int, int]:
        return self.frame.size

    @property
    def pixel_size(self) -> int:
        return self.frame.pixel_size

    def keep(self, name: str, texture) -> None:
        """``texture`` is stage ``name``: for the passes after this one and on the frame."""
        self.textures[name] = texture
        self.frame.keep(self.outputs[name], texture)

    def put(self, name: str, texture) -> None:
        """``texture`` for the passes after this one only (not a stage a frame shows)."""
        self.textures[name] = texture

    def get(self, name: str):
        """The texture of stage ``name`` this frame, or None where it did not run."""
        return self.textures.get(name)


def execute(plan: ChainPlan, runners: dict, ctx: StageContext) -> None:
    """Run every step of ``plan``: ``runners[type(step)].run(step, ctx)``."""
    for step in plan.steps:
        runners[type(step)].run(step, ctx)
