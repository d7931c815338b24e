"""Reading the files a model refers to, safely.

A model names other files: a glTF its buffers and images, an OBJ its ``.mtl`` and textures. Those
names are untrusted input. :class:`SafeResolver` is the only way the loader reads them. It reads
plain files inside the model's own folder (subfolders allowed) and nothing else:

- no URL scheme (``http:``, ``https:``, ``file:``, ...; ``data:`` is decoded by the caller, not
  here), so nothing is ever fetched over a network;
- no absolute path (``/etc/passwd``, ``C:\\x``, ``\\\\server\\share``);
- no path that climbs out of the folder (``../x``), lexically or through a symbolic link;
- only regular files (no devices, FIFOs, folders).

A refused or missing name raises :class:`ResolveError` whose text says which and why; the caller
turns it into a ``LoadError`` or a warning.
"""

from __future__ import annotations

import base64
import binascii
import os
import posixpath
import re
import stat
from pathlib import Path
from urllib.parse import unquote

_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:")
_DRIVE = re.compile(r"^[A-Za-z]:")


class ResolveError(Exception):
    """A referenced file that is refused (``refused`` True) or missing/unreadable. ``str(e)`` is
    the reason (``not found``, ``climbs out of the model's folder``, ...)."""

    def __init__(self, message: str, refused: bool = False):
        super().__init__(message)
        self.refused = refused

    def describe(self, name: str) -> str:
        """``'name' not found`` / ``'name' refused: <reason>``, the name shortened."""
        shown = name if len(name) <= 60 else name[:57] + "..."
        return f"'{shown}' refused: {self}" if self.refused else f"'{shown}' {self}"


class SafeResolver:
    """Reads files named relative to ``folder``, never outside it, never over a network."""

    def __init__(self, folder: str | os.PathLike):
        self.root = Path(os.path.realpath(folder))
        #: every file a name led to (inside the folder), found or not, in the order first asked
        #: for: what the model references (``Scene.files``; the viewer's watch follows them)
        self.referenced: list[Path] = []

    def check(self, name: str, uri: bool = False) -> Path:
        """The real path of ``name`` inside the folder. ``uri``: ``name`` is a URI reference
        (glTF), so percent escapes are decoded first. Raises ResolveError."""
        if not isinstance(name, str) or not name.strip():
            raise ResolveError("empty file name", refused=True)
        if "\x00" in name:
            raise ResolveError("file name contains a NUL byte", refused=True)
        if _DRIVE.match(name):
            raise ResolveError("absolute path", refused=True)
        if _SCHEME.match(name):
            scheme = name.split(":", 1)[0].lower()
            raise ResolveError(f"{scheme}: URI (only files in the model's folder are read)",
                               refused=True)
        if uri:
            name = name.split("#", 1)[0].split("?", 1)[0]
            name = unquote(name)
            if "\x00" in name:
                raise ResolveError("file name contains a NUL byte", refused=True)
        rel = name.strip().replace("\\", "/")
        if rel.startswith("/") or _DRIVE.match(rel) or os.path.isabs(rel):
            raise ResolveError("absolute path", refused=True)
        norm = posixpath.normpath(rel)
        if norm == ".." or norm.startswith("../"):
            raise ResolveError("climbs out of the model's folder", refused=True)
        real = Path(os.path.realpath(self.root / norm))
        try:
            real.relative_to(self.root)
        except ValueError:
            raise ResolveError("leads out of the model's folder (symbolic link)",
                               refused=True) from None
        if real not in self.referenced:
            self.referenced.append(real)
        try:
            st = real.stat()
        except OSError:
            raise ResolveError("not found") from None
        if not stat.S_ISREG(st.st_mode):
            raise ResolveError("not a regular file")
        return real

    def read(self, name: str, uri: bool = False, max_bytes: int | None = None) -> bytes:
        """The bytes of ``name`` (at most ``max_bytes`` of them). Raises ResolveError."""
        real = self.check(name, uri=uri)
        try:
            with open(real, "rb") as f:
                return f.read() if max_bytes is None else f.read(max_bytes)
        except OSError as e:
            raise ResolveError(f"unreadable ({e.strerror or type(e).__name__})") from None


def is_data_uri(uri) -> bool:
    return isinstance(uri, str) and uri[:5].lower() == "data:"


def decode_data_uri(uri: str) -> bytes:
    """The payload of a ``data:`` URI (base64 or percent-encoded). Raises ResolveError."""
    head, sep, payload = uri.partition(",")
    if not sep:
        raise ResolveError("malformed data: URI (no comma)")
    if head.lower().endswith(";base64"):
        try:
            return base64.b64decode("".join(payload.split()), validate=True)
        except (binascii.Error, ValueError):
            raise ResolveError("malformed base64 in data: URI") from None
    return unquote(payload).encode("latin-1", errors="replace")


def data_uri_mime(uri: str) -> str:
    head = uri[5:].partition(",")[0]
    return head.split(";", 1)[0].strip().lower()
