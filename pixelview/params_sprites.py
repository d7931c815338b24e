"""The schema of sprite sheets (``pixelview sprites``; docs/sprites.md): ``SpritesParams``,
registered in ``params.STAGES`` as the group ``sprites``, and the parsing of its pitch list."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ParamError
from .param_fields import P, Params


@dataclass(frozen=True)
class SpritesParams(Params):
    """Sprite sheets: one orthographic, snapped render per direction (and pitch)."""

    directions: int = P(8, "views around the model (yaw steps of 360 / directions degrees, "
                        "starting at camera.yaw)", lo=1, hi=64, cli="--directions")
    pitches: str = P("", "comma-separated pitch angles in degrees, one row of directions each "
                     "('' = camera.pitch)", cli="--pitches")
    sprite_size: int = P(64, "sprite edge in sprite pixels (= blocks; the chain renders "
                         "sprite_size x PixelSize screen pixels)", lo=4, hi=1024, cli="--size")
    frame_ms: int = P(100, "duration of each sprite in the atlas, in milliseconds (an animated "
                      "model's frames last one loop / frames instead)", lo=1, hi=10000,
                      cli="--frame-ms")
    animation: int = P(0, "the glTF animation the sprites play (its index; -1 = none: stills)",
                       lo=-1, hi=63, cli="--animation")
    frames: int = P(8, "animation frames per view, evenly over one loop (a model without the "
                    "animation gets 1)", lo=1, hi=64, cli="--frames")
    clips: str = P("", "the clips the sheet plays: 'all', 'none', or names / indices separated "
                   "by commas ('' = the one 'animation' names)", cli="--clips")
    fps: float = P(0.0, "stepped frames per second: a clip gets round(duration x fps) frames "
                   "(0 = 'frames' evenly over each clip)", lo=0.0, hi=240.0, cli="--fps")
    loop: bool = P(True, "clips loop: the last frame is not the first one again (off: the "
                   "clip's last key is a frame too)", cli="--loop")
    in_place: bool = P(False, "root motion removed: the character walks on the spot (the "
                       "root's horizontal translation taken off)", cli="--in-place")
    lights: str = P("camera", "'camera' = the lights turn with the view (the model turns under "
                    "a fixed light, as a game character does); 'world' = lights fixed to the "
                    "model", choices=("camera", "world"), cli="--sprite-lights")

    def _check(self) -> None:
        parse_pitches(self.pitches)


def parse_pitches(text: str) -> tuple[float, ...]:
    """The pitch list of ``SpritesParams.pitches`` (empty: none given)."""
    out = []
    for part in str(text).replace(" ", "").split(","):
        if not part:
            continue
        try:
            v = float(part)
        except ValueError:
            raise ParamError(f"sprites.pitches must be numbers separated by commas, not "
                             f"{text!r}") from None
        if not -89.9 <= v <= 89.9 or v != v:
            raise ParamError(f"sprites.pitches: {v} is outside -89.9..89.9")
        out.append(v)
    return tuple(out)
