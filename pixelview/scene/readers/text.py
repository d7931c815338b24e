"""Decoding model text files (OBJ, MTL) of unknown encoding."""

from __future__ import annotations

import codecs

from charset_normalizer import from_bytes

_BOMS = (
    (codecs.BOM_UTF32_LE, "utf-32-le"),
    (codecs.BOM_UTF32_BE, "utf-32-be"),
    (codecs.BOM_UTF8, "utf-8"),
    (codecs.BOM_UTF16_LE, "utf-16-le"),
    (codecs.BOM_UTF16_BE, "utf-16-be"),
)


def decode_text(data: bytes) -> str:
    """``data`` as text: a BOM decides (UTF-8/16/32), else UTF-8, else UTF-16 without BOM (NUL
    bytes on alternate positions), else charset-normalizer's best guess, else Latin-1 (which
    decodes any byte). Line endings become ``\\n``."""
    text = None
    for bom, enc in _BOMS:
        if data.startswith(bom):
            text = data[len(bom):].decode(enc, errors="replace")
            break
    if text is None:
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            text = _guess(data)
    return text.replace("\r\n", "\n").replace("\r", "\n")


def _guess(data: bytes) -> str:
    return data.decode(guess_encoding(data), errors="replace")


def guess_encoding(data: bytes) -> str:
    """The encoding :func:`decode_text` decodes BOM-less, not-UTF-8 ``data`` with: UTF-16
    without BOM (NUL bytes on alternate positions), else charset-normalizer's best guess on the
    first MiB, else Latin-1 (which decodes any byte)."""
    head = data[:4096]
    if len(head) >= 4:
        even = head[0::2].count(0) / max(1, len(head[0::2]))
        odd = head[1::2].count(0) / max(1, len(head[1::2]))
        if odd > 0.4 and even < 0.1:
            return "utf-16-le"
        if even > 0.4 and odd < 0.1:
            return "utf-16-be"
    try:
        best = from_bytes(data[: 1 << 20]).best()
        if best is not None and best.encoding:
            codecs.lookup(best.encoding)
            return best.encoding
    except Exception:  # a guess that fails falls through to Latin-1
        pass
    return "latin-1"
