"""The blocks of an OBJ made regular as :func:`.obj._canonical` makes the whole text (issue 23
item 6): tabs (and form feeds, vertical tabs) to blanks, comments removed, runs of blanks to
one, leading and trailing blanks removed, the same substitutions in the same order, one block
(cut at a line end) at a time, on the bytes. And the encoding :func:`.text.decode_text` would
decode the file with, where it is one that leaves ASCII bytes as they are (UTF-8, the one-byte
code pages): the names in ``o`` / ``usemtl`` / ``mtllib`` lines are decoded with it, the rest
stays ASCII (a number or an index with another byte is not plain)."""

from __future__ import annotations

import codecs
import re

from .text import guess_encoding

_BLANKS = bytes.maketrans(b"\t\f\v", b"   ")
_COMMENT = re.compile(rb"#[^\n]*")
_RUNS = re.compile(rb" {2,}")
_LEADING = re.compile(rb"(?m)^ ")
_TRAILING = re.compile(rb" +(?=\n|$)")
_MSVC = re.compile(rb"(?i)#(?:IND|INF|QNAN|SNAN|NAN)")   # the old path's NaN spellings
# its substitutions of them (``obj._MSVC_INF`` / ``_MSVC_NAN``), on ASCII bytes
_MSVC_INF = re.compile(rb"(?i)(?<![\w.#+-])([-+]?)[\d.]*#INF\w*")
_MSVC_NAN = re.compile(rb"(?i)(?<![\w.#+-])[-+]?[\d.]*#(?:IND|QNAN|SNAN|NAN)\w*")
_LIBS = re.compile(rb"(?m)^[ \t]*mtllib[ \t]+([^\n#]*)")   # as the old path finds them


def irregular(data: bytes) -> bool:
    """Whether some block of ``data`` needs :func:`regular`."""
    return (b"\t" in data or b"\f" in data or b"\v" in data or b"#" in data or b"  " in data
            or b"\n " in data or data.startswith(b" ") or b" \n" in data or b" \r\n" in data
            or data.endswith(b" "))


def regular(block: bytes) -> bytes:
    """``block`` (``\\n`` line ends) as the old path's clean-up leaves it."""
    if b"\t" in block or b"\f" in block or b"\v" in block:
        block = block.translate(_BLANKS)
    if b"#" in block:
        if _MSVC.search(block):        # MSVC's 1.#IND / -1.#INF / 1.#QNAN: nan / -inf / nan
            block = _MSVC_NAN.sub(b"nan", _MSVC_INF.sub(rb"\1inf", block))
        block = _COMMENT.sub(b"", block)
    if b"  " in block:
        block = _RUNS.sub(b" ", block)
    if b"\n " in block or block.startswith(b" "):
        block = _LEADING.sub(b"", block)
    if b" \n" in block or block.endswith(b" "):
        block = _TRAILING.sub(b"", block)
    return block


def msvc_numbers(data: bytes) -> bool:
    return bool(_MSVC.search(data))


def libraries(block: bytes, encoding: str) -> list:
    """The ``mtllib`` lines of a raw block, as the old path reads them."""
    if b"mtllib" not in block:
        return []
    return [m.decode(encoding, errors="replace") for m in _LIBS.findall(block)]


def bom(data: bytes) -> int:
    """The length of a UTF-8 byte order mark at the start of ``data`` (``decode_text`` drops
    it and decodes the rest as UTF-8), else 0."""
    return len(codecs.BOM_UTF8) if data.startswith(codecs.BOM_UTF8) else 0


def encoding(data: bytes, block: int) -> str | None:
    """``ascii``, or the ASCII-keeping encoding ``decode_text`` would use, or None (a UTF-16
    BOM, UTF-16, a multi-byte code page). After a UTF-8 BOM: ``utf-8`` when the rest is."""
    start = bom(data)
    if not start and data.isascii():
        return "ascii"
    if data[:2] in (codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE):
        return None
    check = codecs.getincrementaldecoder("utf-8")()
    try:
        for pos in range(start, len(data), block):
            check.decode(data[pos:pos + block])
        check.decode(b"", final=True)
        return "utf-8"
    except UnicodeDecodeError:
        if start:
            return None                # decode_text: the rest with replacement characters
    name = guess_encoding(data)
    try:
        info = codecs.lookup(name)
    except LookupError:
        return None
    every = bytes(range(256)).decode(info.name, errors="replace")
    one_byte = every == "".join(bytes([i]).decode(info.name, errors="replace")
                                for i in range(256))
    return info.name if one_byte and every[:128] == "".join(map(chr, range(128))) else None


def name(raw: bytes, encoding: str) -> str:
    """A name of an ``o`` / ``usemtl`` line; one with a blank other than a space, a control
    character or a line break the old path might split differently is not plain."""
    text = raw.decode(encoding, errors="replace")
    if not text.isprintable():
        raise ValueError(text)
    return text
