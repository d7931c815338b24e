"""Built-in palettes and palette files (data, shared by the GPU passes and the reference).

``load_palette(name_or_path)`` returns an ``(n, 3)`` float64 array of sRGB colours in 0..1
(``n`` in 1..256) from a built-in name (case-insensitive) or a file: a Lospec ``.hex`` file (one
``RRGGBB`` per line, an optional leading ``#``) or a GIMP ``.gpl`` file (``GIMP Palette`` header,
then ``R G B [name]`` lines, ``#`` comments, optional ``Name:``/``Columns:`` lines).

Built-in palettes (sRGB codes as published):

- ``pico8``: the 16 colours of the PICO-8 fantasy console (Lexaloffle), in its index order 0..15.
- ``gameboy``: the 4 greens commonly used for the original Game Boy (DMG-01) screen, darkest to
  lightest (``0F380F 306230 8BAC0F 9BBC0F``).
- ``nes``: the widely used 2C02 NTSC palette of the FCEUX emulator's default table (the one in
  Wikipedia's "List of video game console palettes"); its 64 entries ``NES_2C02_64`` hold 10
  copies of black, ``nes`` keeps the 55 distinct colours in index order (first occurrence).
- ``cga``: the 16-colour IBM CGA RGBI palette as displayed by the IBM 5153 monitor (colour 6 is
  brown ``AA5500``).
- ``cga4_0_low``, ``cga4_0_high``, ``cga4_1_low``, ``cga4_1_high``: the classic 4-colour mode-4
  palettes (palette 0 = green/red/brown-yellow, palette 1 = cyan/magenta/grey-white, low or high
  intensity), with black as the background colour.
- ``grey4``: 4 greys evenly spaced in sRGB codes (``00 55 AA FF``).
"""

from __future__ import annotations

import os

import numpy as np

from .color import to_codes
from .errors import ParamError

MAX_COLORS = 256

PICO8 = ("000000 1D2B53 7E2553 008751 AB5236 5F574F C2C3C7 FFF1E8 "
         "FF004D FFA300 FFEC27 00E436 29ADFF 83769C FF77A8 FFCCAA")

GAMEBOY = "0F380F 306230 8BAC0F 9BBC0F"

NES_2C02_64 = (
    "7C7C7C 0000FC 0000BC 4428BC 940084 A80020 A81000 881400 "
    "503000 007800 006800 005800 004058 000000 000000 000000 "
    "BCBCBC 0078F8 0058F8 6844FC D800CC E40058 F83800 E45C10 "
    "AC7C00 00B800 00A800 00A844 008888 000000 000000 000000 "
    "F8F8F8 3CBCFC 6888FC 9878F8 F878F8 F85898 F87858 FCA044 "
    "F8B800 B8F818 58D854 58F898 00E8D8 787878 000000 000000 "
    "FCFCFC A4E4FC B8B8F8 D8B8F8 F8B8F8 F8A4C0 F0D0B0 FCE0A8 "
    "F8D878 D8F878 B8F8B8 B8F8D8 00FCFC F8D8F8 000000 000000")

CGA16 = ("000000 0000AA 00AA00 00AAAA AA0000 AA00AA AA5500 AAAAAA "
         "555555 5555FF 55FF55 55FFFF FF5555 FF55FF FFFF55 FFFFFF")

CGA4 = {
    "cga4_0_low": "000000 00AA00 AA0000 AA5500",
    "cga4_0_high": "000000 55FF55 FF5555 FFFF55",
    "cga4_1_low": "000000 00AAAA AA00AA AAAAAA",
    "cga4_1_high": "000000 55FFFF FF55FF FFFFFF",
}

GREY4 = "000000 555555 AAAAAA FFFFFF"


def _dedupe(words: list[str]) -> list[str]:
    seen, out = set(), []
    for w in words:
        if w not in seen:
            seen.add(w)
            out.append(w)
    return out


BUILTIN: dict[str, tuple[str, ...]] = {
    "pico8": tuple(PICO8.split()),
    "gameboy": tuple(GAMEBOY.split()),
    "nes": tuple(_dedupe(NES_2C02_64.split())),
    "cga": tuple(CGA16.split()),
    **{k: tuple(v.split()) for k, v in CGA4.items()},
    "grey4": tuple(GREY4.split()),
}


def _hex_to_rgb(words) -> np.ndarray:
    return np.array([[int(w[i:i + 2], 16) for i in (0, 2, 4)] for w in words],
                    dtype=np.float64) / 255.0


def palette_codes(palette: np.ndarray) -> np.ndarray:
    """The 8-bit sRGB codes of a palette (``floor(255 c + 0.5)``)."""
    return to_codes(palette, np.int64)


def _fail(path: str, why: str) -> ParamError:
    return ParamError(f"palette file {os.path.basename(path) or path}: {why}")


def _parse_hex(path: str, text: str) -> list[tuple[int, int, int]]:
    out = []
    for no, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith(";"):
            continue
        word = line[1:] if line.startswith("#") else line
        if len(word) != 6 or any(ch not in "0123456789abcdefABCDEF" for ch in word):
            raise _fail(path, f"line {no} is not an RRGGBB colour: {line[:40]!r}")
        out.append(tuple(int(word[i:i + 2], 16) for i in (0, 2, 4)))
    return out


def _parse_gpl(path: str, text: str) -> list[tuple[int, int, int]]:
    lines = text.splitlines()
    if not lines or lines[0].strip() != "GIMP Palette":
        raise _fail(path, "first line is not 'GIMP Palette'")
    out = []
    for no, raw in enumerate(lines[1:], 2):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.split(":", 1)[0].strip().lower() in ("name", "columns"):
            continue
        parts = line.split()
        try:
            rgb = tuple(int(p) for p in parts[:3])
        except ValueError:
            rgb = ()
        if len(rgb) != 3 or any(not 0 <= v <= 255 for v in rgb):
            raise _fail(path, f"line {no} is not 'R G B [name]' with 0..255 values: "
                              f"{line[:40]!r}")
        out.append(rgb)
    return out


def load_palette(name_or_path: str | os.PathLike) -> np.ndarray:
    """An ``(n, 3)`` float64 sRGB 0..1 palette from a built-in name or a ``.hex``/``.gpl`` file.
    Raises :class:`~pixelview.errors.ParamError` (one line, naming the file) for an unknown
    name, an unreadable or malformed file, no colours, or more than 256 colours."""
    s = os.fspath(name_or_path)
    key = s.strip().lower()
    if key in BUILTIN:
        return _hex_to_rgb(BUILTIN[key])
    ext = os.path.splitext(s)[1].lower()
    if ext not in (".hex", ".gpl"):
        if not os.path.exists(s):
            raise ParamError(f"unknown palette {s!r} (built-in: {', '.join(BUILTIN)}; or a "
                             ".hex or .gpl file)")
        raise _fail(s, "unsupported palette format (use .hex or .gpl)")
    try:
        with open(s, "rb") as f:
            data = f.read()
    except OSError as e:
        raise _fail(s, f"cannot be read ({e.strerror or e})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise _fail(s, "is not UTF-8 text") from None
    colors = _parse_hex(s, text) if ext == ".hex" else _parse_gpl(s, text)
    if not colors:
        raise _fail(s, "holds no colours")
    if len(colors) > MAX_COLORS:
        raise _fail(s, f"holds {len(colors)} colours (at most {MAX_COLORS})")
    return np.array(colors, dtype=np.float64) / 255.0
