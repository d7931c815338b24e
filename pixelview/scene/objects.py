"""Per-object settings from the model file (issue 12; docs/objects.md).

Two sources, applied in this order (a later one wins, key by key):

1. glTF ``extras`` under a ``"pixelview"`` key: on the *material* of a draw item, then on its
   *node* (Blender exports an object's and a material's custom properties there);
2. the side file ``MODEL.pixelview.json`` beside any model (OBJ, PLY and STL have no extras):
   ``{"NAME": {"outline": false, ...}, ...}`` where NAME is a material name or an object (draw
   item) name; material entries first, then object entries.

The keys are the fields of :class:`~pixelview.params_objects.ObjectParams`. An unknown key or a value of
the wrong type is a warning naming the object and the key, and the rest is applied; a side file
that is not JSON (or not a mapping) is a one-line error and the model loads without it. The
result is ``DrawItem.settings`` (the checked overrides, a dict of ObjectParams fields).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from ..errors import ParamError
from ..palettes import BUILTIN, load_palette
from ..params_objects import ObjectParams

KEY = "pixelview"
FIELDS = {f.name for f in ObjectParams.fields()}
#: largest side file read (bytes): it maps names to a few settings
MAX_SIDE_FILE = 4 << 20


def side_file(model) -> Path:
    """``MODEL.pixelview.json`` beside ``model``."""
    p = Path(model)
    return p.with_name(p.name + ".pixelview.json")


def _color(v):
    """A colour as the schema holds it: [r, g, b] in 0..1 or '#rrggbb'."""
    if isinstance(v, str) and len(v) == 7 and v.startswith("#"):
        try:
            return tuple(int(v[i:i + 2], 16) / 255.0 for i in (1, 3, 5))
        except ValueError:
            return v
    return tuple(v) if isinstance(v, list) else v


def _palette(v, base):
    """A palette key: a built-in name, else a file (relative to the model's folder), loaded
    once to check it. Raises ParamError."""
    if v.strip().lower() in BUILTIN or not v.strip():
        return v
    p = Path(v)
    if not p.is_absolute() and base is not None:
        p = Path(base) / p
    load_palette(p)
    return str(p)


def check_settings(raw, where: str, warn, base=None) -> dict:
    """The valid entries of one ``pixelview`` mapping; every bad one warned (``where`` names the
    object) and dropped. ``base``: the model's folder (palette files are found from there)."""
    if not isinstance(raw, dict):
        warn(f"{where}: '{KEY}' settings must be a mapping, not {type(raw).__name__}; ignored")
        return {}
    out = {}
    for k, v in raw.items():
        if k not in FIELDS:
            warn(f"{where}: unknown {KEY} key {k!r} ignored (known: {', '.join(sorted(FIELDS))})")
            continue
        if k == "outline_color":
            v = _color(v)
        default = getattr(ObjectParams(), k)
        if isinstance(default, bool) and type(v) is int and v in (0, 1):
            v = bool(v)     # Blender 3.4 stores a boolean custom property as 0 / 1
        ok_type = (isinstance(v, bool) if isinstance(default, bool) else
                   isinstance(v, int) and not isinstance(v, bool) if isinstance(default, int)
                   else isinstance(v, str) if isinstance(default, str)
                   else isinstance(v, tuple))
        if not ok_type:
            want = {bool: "true or false", int: "an integer", tuple: "[r, g, b] or '#rrggbb'",
                    str: "a palette name or file"}
            warn(f"{where}: {KEY} key {k!r} must be {want[type(default)]}, not {v!r}; ignored")
            continue
        try:
            if k == "palette":
                v = _palette(v, base)
            ObjectParams(**{k: v})
        except (ParamError, TypeError) as e:
            warn(f"{where}: {KEY} key {k!r}: {e}; ignored")
            continue
        out[k] = v
    return out


def gltf_settings(tree: dict, items: list, warn, base=None) -> None:
    """``extras.pixelview`` of each item's material (matched by name) and node, into
    ``item.settings``."""
    mats = {}
    materials = tree.get("materials")
    for i, m in enumerate(materials if isinstance(materials, list) else []):
        if isinstance(m, dict) and isinstance(m.get("extras"), dict) and KEY in m["extras"]:
            name = m.get("name") if isinstance(m.get("name"), str) else f"material {i}"
            mats.setdefault(name, check_settings(m["extras"][KEY], f"material '{name}'", warn,
                                                 base))
    nodes = tree.get("nodes") if isinstance(tree.get("nodes"), list) else []
    node_settings: dict[int, dict] = {}
    for k, item in enumerate(items):
        s = dict(mats.get(item.material.name, {}))
        ni = item.node
        if isinstance(ni, int) and 0 <= ni < len(nodes) and isinstance(nodes[ni], dict):
            node = nodes[ni]
            ex = node.get("extras")
            if isinstance(ex, dict) and KEY in ex:
                if ni not in node_settings:
                    name = node.get("name") if isinstance(node.get("name"), str) else f"node {ni}"
                    node_settings[ni] = check_settings(ex[KEY], f"node '{name}'", warn, base)
                s.update(node_settings[ni])
        if s:
            items[k] = dataclasses.replace(item, settings={**item.settings, **s})


def name_list(names, most: int = 12) -> str:
    """``'a', 'b', 'c'`` (sorted; past ``most``: ``... and N more``), or ``none``."""
    names = sorted(str(n) for n in set(names))
    if not names:
        return "none"
    shown = ", ".join(repr(n) for n in names[:most])
    return shown + (f" and {len(names) - most} more" if len(names) > most else "")


def read_side_file(model, items: list, warn, error) -> None:
    """Apply ``MODEL.pixelview.json`` when it exists: material names first, then item names."""
    path = side_file(model)
    if not path.is_file():
        return
    name = path.name
    try:
        if path.stat().st_size > MAX_SIDE_FILE:
            error(f"{name}: larger than {MAX_SIDE_FILE} bytes; per-object settings ignored")
            return
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        why = " ".join(str(getattr(e, "msg", None) or e).split())[:120]
        error(f"{name}: not JSON ({why}); per-object settings ignored, the model loads")
        return
    if not isinstance(doc, dict):
        error(f"{name}: must map object or material names to settings, not "
              f"{type(doc).__name__}; per-object settings ignored")
        return
    items_by = {it.name for it in items}
    mats_by = {it.material.name for it in items}
    checked = {k: check_settings(v, f"{name}: '{k}'", warn, path.parent)
               for k, v in doc.items()}
    for k in doc:
        if k not in items_by and k not in mats_by:
            warn(f"{name}: no object or material named {k!r}; its settings are unused "
                 f"(the model has objects {name_list(items_by)}; materials "
                 f"{name_list(mats_by)})")
    for k, item in enumerate(items):
        s = dict(item.settings)
        s.update(checked.get(item.material.name, {}))
        s.update(checked.get(item.name, {}))
        items[k] = dataclasses.replace(item, settings=s)


def effective(item, override: ObjectParams | None = None) -> ObjectParams:
    """The item's settings: the panel's / a preset's entry for it when there is one (it
    replaces the file's), else the model file's."""
    if override is not None:
        return override
    return ObjectParams(**item.settings) if item.settings else ObjectParams()
