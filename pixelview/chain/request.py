"""What a caller asks of one frame besides the parameters: ``Pipeline.render(params, request)``.

A ``RenderRequest`` is immutable and passed with every call; the pipeline keeps no switches
that callers set and reset. The parameters (``ChainParams``) say what the picture looks like;
the request says what the caller needs from this frame:

- ``keep``: optional stages to read back (``plan.KEEPABLE``: 'lit' = the linear radiance,
  'subpixel' = the sub-pixel offsets as a texture). A stage view or a dump asks for them; a
  frame that does not pay nothing for them.
- ``timing``: per-pass times (CPU wall around ``ctx.finish()``) in ``Frame.timings``.
- ``framing``: 'view' (fit the model's bounds as seen from the camera) or 'sphere' (fit its
  bounding sphere: the same scale from every direction, for sprite sheets and stability runs).
- ``lights_yaw``: light placement. None: placed for the scene (``place_lights``); a yaw in
  degrees: the lights turn about the up axis with the camera, as placed when the camera's yaw
  was this one (sprite sheets whose lights follow the view).
- ``present``: how the final image is made: 'gpu' = the W x H upscale pass in the frame;
  'blocks' = only the block image, the W x H texture made on demand (a viewer draws the block
  image into the window with one nearest-neighbour draw; a headless read repeats the blocks on
  the CPU: docs/performance.md, the path to the screen). The same pixels either way.
- ``lod_wait``: with levels of detail on (``params.lod``), wait for a scene's levels before its
  first simplified frame (True: a headless render is the same image every time) or draw the
  full mesh until the builder's thread has them (False: the viewer never stalls).
- ``skip_unused``: skip the work that provably changes no byte (docs/performance.md, "Only
  used work"): the full-screen edge stages shade only the tiles near covered pixels, lights
  whose every term is exactly 0 never reach the shader. False: every pixel and light, as
  before (the tests and the benchmark compare the two).

- ``pose``: the pose of the loaded scene to draw (``pose.Pose``: clip, time, in place,
  framing); None: the pipeline's own (``Pipeline.set_pose``, the rest pose after a load).
- ``motion``: also write the motion vectors (the stage ``motion``: where each pixel's surface
  point was in the previous frame; docs/algorithm.md, "Motion vectors") from
  ``previous_pose`` and ``previous_camera`` (a ``CameraParams``; None: this frame's pose or
  camera).

More fields (per-object settings) are added here, with defaults that leave today's frames as
they are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..params import CameraParams
from .plan import KEEPABLE
from .pose import Pose

FRAMINGS = ("view", "sphere")
PRESENTS = ("gpu", "blocks")


@dataclass(frozen=True)
class RenderRequest:
    keep: frozenset = frozenset()
    timing: bool = False
    framing: str = "view"
    lights_yaw: float | None = None
    present: str = "gpu"
    lod_wait: bool = True
    skip_unused: bool = True
    pose: Pose | None = None
    motion: bool = False
    previous_pose: Pose | None = None
    previous_camera: CameraParams | None = None

    def __post_init__(self) -> None:
        keep = frozenset(self.keep)
        unknown = keep - set(KEEPABLE)
        if unknown:
            raise ValueError(f"unknown stages to keep: {', '.join(sorted(unknown))} "
                             f"(keepable: {', '.join(KEEPABLE)})")
        if self.framing not in FRAMINGS:
            raise ValueError(f"framing must be one of {FRAMINGS}, not {self.framing!r}")
        if self.present not in PRESENTS:
            raise ValueError(f"present must be one of {PRESENTS}, not {self.present!r}")
        object.__setattr__(self, "keep", keep)

    @classmethod
    def everything(cls, **kw) -> "RenderRequest":
        """Keep every optional stage (a stage dump, the parity tests)."""
        return cls(keep=frozenset(KEEPABLE), **kw)

    def replace(self, **changes) -> "RenderRequest":
        return replace(self, **changes)


#: the plain request: the final image and the stages the parameters need anyway
DEFAULT = RenderRequest()
