"""The stage view: one stage texture of the current frame drawn into the window's view area
(the final image as its block image, one nearest-neighbour draw; any other stage over its value
range, one channel grey where it shares a texture)."""

from __future__ import annotations

from ..errors import PixelviewError
from .blit import fit_rect


def draw_stage(core, target) -> dict:
    """Draw the stage the viewer shows (``core.stage``, else the final image) into the view
    rectangle of ``target``, over the value range of the panel; returns the state changes
    (``ViewerState`` fields: the stage whose range the panel holds, back to the final image
    where a stage cannot be shown) for the core to apply."""
    asked: dict = {}
    name = core.stage if core.stage in core.stage_names() else "final"
    blocks = name == "final" and core.frame.presents_blocks
    try:
        # (the final image as its block image: asking for frame.final would make the
        # W x H one)
        tex = core.frame.stage_texture("final_blocks") if blocks else \
            core.frame.final if name == "final" else core.frame.stage_texture(name)
    except (KeyError, PixelviewError) as e:
        core.show_error(f"stage {name}: {e}")
        asked["stage"], tex, blocks = "final", core.frame.final, False
    if name != core.range_stage:        # a new stage view starts at its natural range
        core.panel.stage_range = list(core.frame.stage_range(name))
        asked["range_stage"] = name
    rng = (0.0, 1.0) if name == "final" else core.panel.stage_range
    vx, vy, vw, vh = core.view_rect()
    crop, size = (1.0, 1.0), tex.size
    k = tex.size[0] / max(1, core.frame.size[0])
    if blocks:
        # the block image, one nearest-neighbour draw into the window (no W x H upscale)
        size, crop = core.frame.size, core.frame.final_crop
        k = 1.0 / core.frame.pixel_size
    x, y, w, h = fit_rect(size, (vw, vh))
    # a snapped camera's sub-block remainder, in texels of the texture drawn
    sx, sy = core.frame.display_shift
    if not core.blit.draw(tex, target, (vx + x, vy + y, w, h), rng, crop=crop,
                          channel=core.frame.stage_channel(name), shift=(sx * k, sy * k)):
        core.show_error(f"stage {name}: integer texture ({tex.dtype}), cannot be shown")
        asked["stage"] = "final"
    return asked
