"""Limits on what one model file may make pixelview read, decode and upload.

Each limit has a default that real scans pass and a command-line flag that raises it; past a
limit the load ends in one line that names the limit and the flag, before the expensive work
(the file size is checked on ``stat``, OBJ / PLY / STL element counts on the text or header
before parsing, texture sizes on the image header; decoded glTF counts after decoding).

Defaults and why:

- file size 2048 MiB: the Stanford Lucy scan (28M triangles) is a 508 MB binary PLY, a
  10M-triangle photogrammetry scan about 1 GB as OBJ; a model the loader would need many GB of
  memory for is refused before it is read;
- 50 million vertices and 50 million triangles (decoded, all meshes of the file, instances
  counted once): Lucy's 28M triangles pass; past that the upload alone is several GB of GPU
  memory;
- 64 Mpx per texture (an 8192 x 8192 texture; photogrammetry atlases are 8K) and 4x that per
  file: 256 MiB of RGBA8 for one texture, 1 GiB for all;
- 100,000 glTF nodes and a node chain at most 1,000 deep (issue 23 item 3: a 10,000-deep chain
  of plain nodes above a skinned mesh took 70 s to make a sheet of): the shared corpus's
  deepest is 21 (lumberjack's rig) and its largest 62 nodes; a city of 20,000 instances of one
  mesh (2.6 s to load here) passes; the node walk costs about 0.1 ms a node (100,000 plain
  nodes: 11.6 s on the loaded 2-core VM), so a million would be two minutes of work for nothing.
  The count is refused before the walk, the depth while the tree is walked, before any mesh is
  decoded;
- 4,096 frames per sprite sheet (all clips, ``round(duration x fps)`` each, or ``sprites.frames``):
  a 60 s clip at 30 fps is 1,800; 4,096 frames of 64 x 64 sprites in 8 directions is a 537 MB
  image. A clip whose last key is at 1e9 s asked for 4e9 frames (a MemoryError); refused when
  the clips are planned, before anything is posed or rendered.

The flags (``--max-file-mb``, ``--max-vertices``, ``--max-triangles``, ``--max-texture-mpx``,
``--max-nodes``, ``--max-node-depth``, ``--max-sheet-frames``)
are read by ``pixelview``, ``render`` and ``sprites``, and each passes the resulting
``LoadLimits`` to its loads (``load_scene(path, limits)``, the viewer's loader, every sprite job);
there is no process-wide setting. A load given no limits uses these defaults.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass, field


@dataclass(frozen=True)
class LoadLimits:
    file_mb: int = field(default=2048, metadata={"flag": "--max-file-mb",
                                                 "help": "largest model file read, in MiB"})
    vertices: int = field(default=50_000_000, metadata={
        "flag": "--max-vertices", "help": "most vertices one model file may decode"})
    triangles: int = field(default=50_000_000, metadata={
        "flag": "--max-triangles", "help": "most triangles one model file may decode"})
    texture_mpx: int = field(default=64, metadata={
        "flag": "--max-texture-mpx",
        "help": "largest texture decoded, in megapixels (a file may decode 4x this in all)"})
    nodes: int = field(default=100_000, metadata={
        "flag": "--max-nodes", "help": "most glTF nodes one model file may have"})
    node_depth: int = field(default=1_000, metadata={
        "flag": "--max-node-depth", "help": "deepest glTF node chain (a root is depth 1)"})
    sheet_frames: int = field(default=4_096, metadata={
        "flag": "--max-sheet-frames",
        "help": "most frames one sprite sheet may render (all clips: duration x fps each)"})

    @property
    def file_bytes(self) -> int:
        return int(self.file_mb) * 2**20

    @property
    def texture_pixels(self) -> int:
        return int(self.texture_mpx) * 2**20

    @property
    def total_texture_pixels(self) -> int:
        return 4 * self.texture_pixels

    def flag(self, name: str) -> str:
        return next(f.metadata["flag"] for f in dataclasses.fields(self) if f.name == name)

    def check_count(self, ctx, what: str, count: int, noun: str | None = None) -> None:
        """LoadError in ``ctx`` when ``count`` ``what`` ("vertices", "triangles", "nodes") is
        over; ``noun``: how the count reads when it is not "<count> <what>"."""
        msg = self.over(what, count, noun)
        if msg:
            ctx.fail(msg)

    def over(self, what: str, count: int, noun: str | None = None) -> str | None:
        """The message when ``count`` is over the limit ``what`` (None: within it)."""
        limit = getattr(self, what)
        if count <= limit:
            return None
        return (f"{noun or f'{count:,} {what}'}, over the limit of {limit:,} "
                f"({self.flag(what)} raises it)")


DEFAULT = LoadLimits()


def default() -> LoadLimits:
    """The limits ``load_scene`` uses when given none. There is no process-wide setting: a
    command passes the limits of its flags to every load (``load_scene(path, limits)``)."""
    return DEFAULT


def add_arguments(parser) -> None:
    group = parser.add_argument_group("load limits")
    for f in dataclasses.fields(LoadLimits):
        group.add_argument(f.metadata["flag"], dest=f"limit_{f.name}", type=_positive,
                           default=None, metavar="N",
                           help=f"{f.metadata['help']} (default {f.default:,})")


def from_args(args) -> LoadLimits:
    """The limits named on the command line (the others at their defaults)."""
    kw = {f.name: getattr(args, f"limit_{f.name}") for f in dataclasses.fields(LoadLimits)
          if getattr(args, f"limit_{f.name}", None) is not None}
    return LoadLimits(**kw)


def _positive(text: str) -> int:
    try:
        v = int(text.replace("_", "").replace(",", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, not {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {v}")
    return v
