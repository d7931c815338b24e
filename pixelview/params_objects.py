"""The schema of per-object settings (docs/objects.md): ``ObjectParams`` (from glTF
``extras.pixelview``, a ``MODEL.pixelview.json`` side file, the panel and presets) and the
``objects`` group of a parameter dict, read into ``ChainParams.objects``."""

from __future__ import annotations

from dataclasses import dataclass

from .errors import ParamError
from .param_fields import MAX_TOON_BANDS, P, Params


@dataclass(frozen=True)
class ObjectParams(Params):
    """Per-object settings (docs/objects.md): from glTF ``extras.pixelview`` on nodes and
    materials, a ``MODEL.pixelview.json`` side file, the panel and presets. Each default means
    'as the chain': an object with all defaults is drawn exactly as without the feature."""

    outline: bool = P(True, "draw outline blocks that belong to this object (off: no line in "
                      "or around it)")
    outline_color: tuple = P((), "this object's outline colour (sRGB, 0..1; () = "
                             "pixelate.outline_color)")
    edges: bool = P(True, "take part in the edges (off: no outline on the object's own blocks, "
                    "inner edges gone; its silhouette on the background stays)")
    dither: bool = P(True, "dither the object's blocks (off: plain nearest quantisation)")
    toon_bands: int = P(-1, "toon bands of this object (-1 = lighting.toon_bands, 0 = off, "
                        "2..16 evenly spaced)", lo=-1, hi=MAX_TOON_BANDS)
    palette: str = P("", "this object's palette: a built-in name or a .hex / .gpl file ('' = "
                     "dither.palette)")
    outer_lines: bool = P(True, "the line stage's outer lines of this object (its silhouette; "
                          "docs/lines.md)")
    inner_lines: bool = P(True, "the line stage's inner lines of this object (creases, edges "
                          "inside it)")

    def _check(self) -> None:
        for name in ("outline", "edges", "dither", "outer_lines", "inner_lines"):
            if not isinstance(getattr(self, name), bool):
                raise ParamError(f"object {name} must be true or false, not "
                                 f"{getattr(self, name)!r}")
        if isinstance(self.toon_bands, bool) or not isinstance(self.toon_bands, int):
            raise ParamError(f"object toon_bands must be an integer, not {self.toon_bands!r}")
        if not isinstance(self.palette, str):
            raise ParamError(f"object palette must be a name or a file, not {self.palette!r}")
        if self.toon_bands == 1:
            raise ParamError("object toon_bands must be -1 (the chain's), 0 (off) or 2..16")
        c = self.outline_color
        if len(c) not in (0, 3) or any(isinstance(x, bool) or not isinstance(x, (int, float))
                                       or not 0.0 <= x <= 1.0 for x in c):
            raise ParamError("object outline_color must be three numbers in 0..1 (or empty)")
        if self.palette.strip().lower() == "auto":
            raise ParamError("object palette cannot be 'auto' (the frame's palette is the "
                             "chain's dither.palette)")

    @property
    def stage(self) -> str:
        return "object"

    def changed(self) -> dict:
        """The fields that differ from the defaults (what a preset or a side file holds)."""
        d = ObjectParams().to_dict()
        return {k: v for k, v in self.to_dict().items() if v != d[k]}


def objects_from_dict(v) -> tuple:
    if not isinstance(v, dict) or not all(isinstance(k, str) and isinstance(o, dict)
                                          for k, o in v.items()):
        raise ParamError("parameter group 'objects' must map object names to mappings")
    out = {}
    for name, o in v.items():
        try:
            out[name] = ObjectParams.from_dict(o)
        except (TypeError, ParamError) as e:
            raise ParamError(f"objects.{name}: {e}") from None
    return tuple(sorted(out.items()))
