"""Looping GIF and APNG previews, one per tag (clip x direction), from a
:class:`~.sheet.Sheet` (docs/sprites.md).

Exact colours: a GIF's colour table is the sheet's (``sheet.colour_table``: the palette in its
order, then any other colour the frames hold, then one transparent entry) and every pixel is
looked up in it, never re-quantised; a sheet with more than 255 colours (no palette) is refused
for GIF with the reason (APNG has no limit). Transparency: alpha 0 is the GIF's transparent
index (each frame replaces the last: disposal 2) and APNG keeps RGBA (each frame replaces its
region: blend "source"; written as ``.apng``).

Timing: identical consecutive frames are merged first, their times joined, so the timeline is
unchanged. A GIF counts hundredths of a second: a frame lasts the difference of the clip's
running time rounded to the hundredth at its ends (8, 9, 8 cs at 12 fps: the running sum is
the clip's time at every frame, within 5 ms). An APNG frame's delay is a fraction
(``delay_num / delay_den``, 16 bits each): the frame's length in seconds as the nearest such
fraction (1/12 at 12 fps: exact), written into the ``fcTL`` chunks whatever the Pillow version.
"""

from __future__ import annotations

import io
import struct
import zlib
from fractions import Fraction
from pathlib import Path

import numpy as np

from ...errors import ParamError
from ...image_files import atomic, pil, write_bytes
from ..sheet import Sheet, colour_table, indexed, safe_name, ticks

U16 = 65535


def preview_paths(sheet: Sheet, stem, ext: str) -> list[Path]:
    stem = Path(stem)
    return [stem.with_name(f"{stem.name}.{safe_name(t.name)}.{ext}") for t in sheet.tags]


def check_gif(sheet: Sheet):
    """The GIF colour table of ``desc``, or ParamError with the reason (before any file)."""
    alpha = sheet.image[..., 3]
    if np.any((alpha > 0) & (alpha < 255)):
        raise ParamError(f"{sheet.name}: partly transparent pixels have no GIF colour: use "
                         "--format apng")
    return colour_table(sheet)


def runs(sheet: Sheet, tag, images) -> list:
    """[(image, start s, end s)] of a tag's frames, identical consecutive ``images`` merged."""
    out = []
    for i, im in zip(tag.frames, images):
        f = sheet.frames[i]
        if out and np.array_equal(out[-1][0], im):
            out[-1][2] = f.end
        else:
            out.append([im, f.start, f.end])
    return out


def delay_fraction(seconds: float) -> tuple[int, int]:
    """(num, den), both 16-bit, nearest to ``seconds`` (an APNG frame's delay)."""
    s = min(max(float(seconds), 1.0 / U16), float(U16))
    den = max(1, min(U16, int(U16 / s)))
    f = Fraction(s).limit_denominator(den)
    while f.numerator > U16 or f.numerator == 0:
        den = max(1, den - 1)
        f = Fraction(s).limit_denominator(den)
        if den == 1:
            f = Fraction(max(1, min(U16, round(s))), 1)
    return f.numerator, f.denominator


def set_apng_delays(data: bytes, delays: list) -> bytes:
    """The APNG ``data`` with its ``fcTL`` chunks' delays set to ``delays`` [(num, den)], in
    order (each chunk's CRC recomputed)."""
    out = bytearray(data)
    pos, k = 8, 0
    while pos + 8 <= len(out):
        n, kind = struct.unpack(">I4s", out[pos:pos + 8])
        if kind == b"fcTL":
            if k >= len(delays):
                raise ValueError("more APNG frames than delays")
            body = pos + 8
            out[body + 20:body + 24] = struct.pack(">HH", *delays[k])
            out[body + n:body + n + 4] = struct.pack(">I", zlib.crc32(out[pos + 4:body + n]))
            k += 1
        pos += 12 + n
    if k not in (0, len(delays)):           # 0: one frame, written as a still PNG
        raise ValueError(f"{k} APNG frames for {len(delays)} delays")
    return bytes(out)


def write_gifs(sheet: Sheet, stem) -> list[Path]:
    Image = pil()[0]
    table, transparent, index = check_gif(sheet)
    flat_pal = table[:, :3].reshape(-1).tolist()
    out = []
    for tag, path in zip(sheet.tags, preview_paths(sheet, stem, "gif")):
        frames, ms = [], []
        for px, t0, t1 in runs(sheet, tag, [indexed(sheet.frame_image(i), index, transparent)
                                            for i in tag.frames]):
            im = Image.fromarray(px, "P")
            im.putpalette(flat_pal)
            frames.append(im)
            ms.append(10 * (ticks(t1, 100) - ticks(t0, 100)))     # whole centiseconds
        kw = {"loop": 0} if tag.loop else {}
        with atomic(path) as tmp:
            frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                           duration=ms, disposal=2, transparency=transparent,
                           optimize=False, **kw)
        out.append(path)
    return out


def write_apngs(sheet: Sheet, stem) -> list[Path]:
    Image = pil()[0]
    out = []
    for tag, path in zip(sheet.tags, preview_paths(sheet, stem, "apng")):
        merged = runs(sheet, tag, [sheet.frame_image(i) for i in tag.frames])
        frames = [Image.fromarray(px, "RGBA") for px, _, _ in merged]
        delays = [delay_fraction(t1 - t0) for _, t0, t1 in merged]
        buf = io.BytesIO()
        frames[0].save(buf, format="PNG", save_all=True, append_images=frames[1:],
                       duration=[min(U16, 1000.0 * n / d) for n, d in delays], disposal=0,
                       blend=0, default_image=False, loop=0 if tag.loop else 1)
        out.append(write_bytes(path, set_apng_delays(buf.getvalue(), delays)))
    return out
