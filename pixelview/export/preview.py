"""Looping GIF and APNG previews, one per tag (clip x direction), from a sheet description
(docs/sprites.md).

Exact colours: a GIF's colour table is the sheet's (``sheet.colour_table``: the palette in its
order, then any other colour the frames hold, then one transparent entry) and every pixel is
looked up in it, never re-quantised; a sheet with more than 255 colours (no palette) is refused
for GIF with the reason (APNG has no limit). Transparency: alpha 0 is the GIF's transparent
index (each frame replaces the last: disposal 2) and APNG keeps RGBA (each frame replaces its
region: blend "source"; written as ``.apng``). Durations: APNG in milliseconds; GIF in hundredths of a second, so each
frame's duration is rounded to the nearest 10 ms. Identical consecutive frames are merged by the
encoder with their durations added, so the timeline is unchanged.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParamError
from .sheet import SheetDesc, colour_table, indexed, safe_name


def preview_paths(desc: SheetDesc, stem, ext: str) -> list[Path]:
    stem = Path(stem)
    return [stem.with_name(f"{stem.name}.{safe_name(t.name)}.{ext}") for t in desc.tags]


def check_gif(desc: SheetDesc):
    """The GIF colour table of ``desc``, or ParamError with the reason (before any file)."""
    alpha = desc.color[..., 3]
    if np.any((alpha > 0) & (alpha < 255)):
        raise ParamError(f"{desc.name}: partly transparent pixels have no GIF colour: use "
                         "--format apng")
    return colour_table(desc)


def write_gifs(desc: SheetDesc, stem) -> list[Path]:
    from PIL import Image

    from .images import atomic

    table, transparent, index = check_gif(desc)
    flat_pal = table[:, :3].reshape(-1).tolist()
    out = []
    for tag, path in zip(desc.tags, preview_paths(desc, stem, "gif")):
        frames = []
        for i in tag.frames:
            im = Image.fromarray(indexed(desc.frame_image(i), index, transparent), "P")
            im.putpalette(flat_pal)
            frames.append(im)
        ms = [10 * max(1, round(desc.frames[i].duration_ms / 10)) for i in tag.frames]
        kw = {"loop": 0} if tag.loop else {}
        with atomic(path) as tmp:
            frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                           duration=ms, disposal=2, transparency=transparent,
                           optimize=False, **kw)
        out.append(path)
    return out


def write_apngs(desc: SheetDesc, stem) -> list[Path]:
    from PIL import Image

    from .images import atomic

    out = []
    for tag, path in zip(desc.tags, preview_paths(desc, stem, "apng")):
        frames = [Image.fromarray(desc.frame_image(i), "RGBA") for i in tag.frames]
        ms = [max(1, desc.frames[i].duration_ms) for i in tag.frames]
        with atomic(path) as tmp:
            frames[0].save(tmp, format="PNG", save_all=True, append_images=frames[1:],
                           duration=ms, disposal=0, blend=0, default_image=False,
                           loop=0 if tag.loop else 1)
        out.append(path)
    return out
