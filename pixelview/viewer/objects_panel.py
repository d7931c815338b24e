"""The panel's *objects* section (issue 12; docs/objects.md): the model's objects, the one
selected (in the list, or by clicking it in the view: ``pick`` reads the ID buffer), and its
settings. Editing an object stores its complete settings in ``ChainParams.objects`` (so presets
save them); *file settings* removes the entry, and the model file's settings apply again.
"""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from ..errors import ParamError
from ..palettes import load_palette
from ..param_fields import MAX_TOON_BANDS
from ..params import ChainParams
from ..params_objects import ObjectParams
from ..scene.objects import effective
from .blit import fit_rect


def pick(frame, u: float, v: float) -> int:
    """The object id under image position ``(u, v)`` (0..1, from the top-left) of ``frame``:
    its ID buffer (full resolution, or the block G-buffer); 0 = background / none."""
    if frame is None or "ids" not in frame.stages or not (0 <= u < 1 and 0 <= v < 1):
        return 0
    ids = frame.read("ids")
    h, w = ids.shape[:2]
    return int(np.rint(ids[min(h - 1, int(v * h)), min(w - 1, int(u * w))]))


def image_uv(core, x, y) -> tuple[float, float] | None:
    """Window position -> (u, v) on the image the viewer shows (0..1 from its top-left)."""
    if core.frame is None:
        return None
    sx = core.fb_size[0] / core.window_size[0]
    sy = core.fb_size[1] / core.window_size[1]
    vx, vy, vw, vh = core.view_rect()
    rx, ry, rw, rh = fit_rect(core.frame.size, (vw, vh))
    fx, fy = x * sx - (vx + rx), (core.window_size[1] - y) * sy - (vy + ry)
    if not (0 <= fx < rw and 0 <= fy < rh):
        return None
    return fx / rw, 1.0 - fy / rh


def pick_click(core, x, y) -> int:
    """A click at window ``(x, y)``: select the object under it in the panel (0: none)."""
    uv = image_uv(core, x, y)
    if uv is None:
        return 0
    with core.gpu.activate():
        oid = pick(core.frame, *uv)
    core.panel.objects.select(oid)
    if oid:
        name = next((it.name for it in core.pipeline.scene.scene.items
                     if it.object_id == oid), "?")
        core.say(f"object {name} selected (panel > objects)", 3.0)
    return oid


class ObjectsSection:
    def __init__(self) -> None:
        self.selected: int = 0        # object id (DrawItem.object_id); 0 = none
        self.open_request = False     # open the section next frame (an object was clicked)
        self.error: str | None = None  # the last refused edit (a palette that does not load)

    def select(self, object_id: int) -> None:
        self.selected = int(object_id)
        self.open_request = self.selected > 0

    def draw(self, params: ChainParams, items, record) -> ChainParams:
        """``items``: the scene's draw items; ``record(key)`` notes the last widget's rect."""
        if not items:
            return params
        if self.open_request:
            imgui.set_next_item_open(True, imgui.Cond_.always)
            self.open_request = False
        if not imgui.collapsing_header(f"objects ({len(items)})##objects"):
            return params
        by_id = {it.object_id: it for it in items}
        imgui.begin_child("##object_list", (0, min(6, len(items)) * 19 + 6),
                          imgui.ChildFlags_.borders)
        for it in items[:2000]:
            own = params.object(it.name) is not None
            label = f"{it.name}{' *' if own else ''}  ({it.material.name})##obj{it.object_id}"
            if imgui.selectable(label, it.object_id == self.selected)[0]:
                self.selected = it.object_id
        imgui.end_child()
        record("objects.list")
        imgui.set_item_tooltip("click an object here or in the view (left click, no drag); "
                               "* = settings set here or by a preset")
        item = by_id.get(self.selected)
        if item is None:
            imgui.text_disabled("no object selected")
            return params
        cur = effective(item, params.object(item.name))
        new = self._editor(item, cur, record)
        if new != cur:
            params = params.set_object(item.name, new)
        if params.object(item.name) is not None:
            if imgui.small_button("file settings##objects"):
                params = params.set_object(item.name, None)
            imgui.set_item_tooltip("forget the settings made here: the model file's apply")
        return params

    def _editor(self, item, cur: ObjectParams, record) -> ObjectParams:
        imgui.text(f"{item.name} (id {item.object_id})")
        if item.settings:
            imgui.text_disabled(f"from the file: {item.settings}")
        kw = cur.to_dict()
        _, kw["outline"] = imgui.checkbox("outline##object", cur.outline)
        record("objects.outline")
        own = bool(cur.outline_color)
        changed, own = imgui.checkbox("own outline colour##object", own)
        record("objects.own_color")
        if own:
            col = list(cur.outline_color) if cur.outline_color else [1.0, 1.0, 1.0]
            _, col = imgui.color_edit3("colour##object", col)
            kw["outline_color"] = tuple(round(min(1.0, max(0.0, c)), 6) for c in col)
        else:
            kw["outline_color"] = ()
        _, kw["edges"] = imgui.checkbox("edges##object", cur.edges)
        record("objects.edges")
        imgui.set_item_tooltip("off: no outline on the object's own blocks (its inner edges); "
                               "its silhouette on the background stays")
        _, kw["dither"] = imgui.checkbox("dither##object", cur.dither)
        record("objects.dither")
        _, bands = imgui.slider_int("toon bands##object", cur.toon_bands, -1, MAX_TOON_BANDS)
        record("objects.toon_bands")
        imgui.set_item_tooltip("-1 = the chain's (lighting.toon_bands), 0 = off, 2..16 bands")
        if bands == 1:      # one band is no setting: step over it
            bands = 0 if cur.toon_bands >= 2 else 2
        kw["toon_bands"] = bands
        kw["outline_color"] = tuple(kw["outline_color"])
        changed, pal = imgui.input_text("palette##object", cur.palette)
        record("objects.palette")
        imgui.set_item_tooltip("a built-in palette name or a .hex / .gpl file ('' = the chain's "
                               "dither.palette); applied when it loads")
        if changed:
            try:
                if pal.strip():
                    load_palette(pal)
                kw["palette"] = pal.strip()
                self.error = None
            except ParamError as e:
                self.error = str(e)
        if self.error:
            imgui.text_colored((1.0, 0.45, 0.4, 1.0), self.error)
        try:
            return ObjectParams(**kw)
        except Exception as e:  # noqa: BLE001 - a value the schema refuses stays out
            self.error = str(e)
            return cur
