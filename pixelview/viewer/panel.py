"""The parameter panel, generated from the dataclasses of ``pixelview.params``.

Every field of every stage gets a widget chosen from its type and metadata: a checkbox for a
bool, a combo for ``choices``, a colour editor for a 3-tuple in 0..1, a (log) slider for a number
with ``lo``/``hi`` (a drag field where the range is too wide for a slider), a text field for a
free string. The parameters users asked for by name sit at the top. Nothing here lists a
parameter by hand except that top row; a new field in ``params.py`` shows up by itself.

``Panel.draw`` returns the new ``ChainParams`` and the actions the user asked for (buttons), and
records each widget's screen rectangle in ``rects`` (the window tests click them).
"""

from __future__ import annotations

import dataclasses
import math

from imgui_bundle import imgui

from ..sprites.export.formats import FORMATS, TIPS
from . import actions as registry

from ..errors import ParamError
from ..params import STAGES, ChainParams
from ..styles import matching_style, names as style_names, switch_style
from .objects_panel import ObjectsSection

# (stage, field, label): the parameters asked for by name, at the top of the panel
TOP = (("lighting", "N", "N"), ("lighting", "M", "M"), ("lighting", "beta", "beta"),
       ("pixelate", "pixel_size", "PixelSize"), ("dither", "dither_size", "DitherSize"),
       ("lighting", "lights", "lights"))
SLIDER_SPAN = 10000.0  # wider ranges get a drag field: a slider pixel would jump too far
WIDTH = 360
ERROR_COLOR = (1.0, 0.45, 0.4, 1.0)


@dataclasses.dataclass
class PanelResult:
    params: ChainParams
    stage: str
    actions: set


def _format(f: dataclasses.Field) -> str:
    step = f.metadata.get("step")
    if step:
        decimals = max(0, min(6, -int(math.floor(math.log10(step)))))
        return f"%.{decimals}f"
    return "%.3f" if f.metadata.get("log") else "%.2f"


def _tooltip(doc: str) -> None:
    if doc:
        imgui.set_item_tooltip(doc)  # the bindings pass text through "%s": no escaping


def field_widget(label: str, f: dataclasses.Field, value, editable_size: bool = True):
    """One widget for one field; returns (changed, new value)."""
    m = f.metadata
    lo, hi = m.get("lo"), m.get("hi")
    if isinstance(value, bool):
        return imgui.checkbox(label, value)
    if m.get("choices") is not None:
        items = [str(c) for c in m["choices"]]
        changed, idx = imgui.combo(label, items.index(str(value)), items)
        return changed, m["choices"][idx]
    if isinstance(value, tuple) and len(value) == 3 and all(0.0 <= v <= 1.0 for v in value):
        changed, col = imgui.color_edit3(label, [float(v) for v in value])
        return changed, tuple(round(min(1.0, max(0.0, c)), 6) for c in col)
    if isinstance(value, tuple) and len(value) == 2:
        if not editable_size:
            imgui.text(f"{f.name}: {value[0]} x {value[1]} (follows the window)")
            return False, value
        changed, v = imgui.input_int2(label, [int(x) for x in value])
        return changed, tuple(max(1, int(x)) for x in v)
    if isinstance(value, str):
        return imgui.input_text(label, value)
    if isinstance(value, int):
        if lo is not None and hi is not None and hi - lo <= 1000:
            return imgui.slider_int(label, value, int(lo), int(hi))
        return imgui.drag_int(label, value, 1.0, int(lo or 0), int(hi or 0))
    if isinstance(value, float):
        if m.get("log") and lo is not None and hi is not None:
            return imgui.slider_float(label, value, float(lo), float(hi), _format(f),
                                      imgui.SliderFlags_.logarithmic)
        if lo is not None and hi is not None and hi - lo <= SLIDER_SPAN:
            return imgui.slider_float(label, value, float(lo), float(hi), _format(f))
        speed = float(m.get("step") or 0.01)
        return imgui.drag_float(label, value, speed, float(lo or 0), float(hi or 0), _format(f))
    imgui.text(f"{f.name}: {value!r}")
    return False, value


class Panel:
    def __init__(self) -> None:
        self.rects: dict[str, tuple[float, float, float, float]] = {}
        self.errors: dict[str, str] = {}
        self.preset_path = "preset.json"
        self.screenshot_scale = 1
        self.sprite_formats = ["png"]     # export.formats.FORMATS the sprite export writes
        self.sprite_trim = False
        self.stage_range = [0.0, 1.0]
        self.expand_all = False  # open every stage group (tests, --expand-panel)
        self.watch = False       # the viewer's watch state, shown by the checkbox
        self.objects = ObjectsSection()
        # (params, the style they match): ``matching_style`` reads and checks every style
        # file, most of the panel's time in a profile of the playing viewer; asked again only when
        # the parameters change
        self._style_of: tuple = (None, None)

    def _record(self, key: str, label_right: bool = True) -> None:
        """The last widget's frame (without the label on its right), in window pixels."""
        lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        x1 = min(hi.x, lo.x + imgui.calc_item_width()) if label_right else hi.x
        self.rects[key] = (lo.x, lo.y, x1, hi.y)

    def _field(self, params: ChainParams, stage: str, f, label: str, key: str,
               editable_size: bool) -> ChainParams:
        value = getattr(getattr(params, stage), f.name)
        changed, new = field_widget(f"{label}##{key}", f, value, editable_size)
        self._record(key)
        _tooltip(f.metadata.get("doc", ""))
        if changed and new != value:
            try:
                params = params.set(stage, **{f.name: new})
                self.errors.pop(key, None)
            except ParamError as e:
                self.errors[key] = str(e)
        if key in self.errors:
            imgui.text_colored(ERROR_COLOR, self.errors[key])
        return params

    def draw(self, params: ChainParams, stage: str, stage_names, *, top: float,
             height: float, editable_size: bool, items=()) -> PanelResult:
        """``items``: the model's draw items, for the objects section."""
        actions: set[str] = set()
        imgui.set_next_window_pos((0, top), imgui.Cond_.always)
        imgui.set_next_window_size((WIDTH, height), imgui.Cond_.always)
        flags = imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize | \
            imgui.WindowFlags_.no_collapse
        # compact rows: the panel holds the top row, nine groups, the objects and the file
        # actions within a 640-pixel window (tests/test_viewer_window.py wants it so)
        imgui.push_style_var(imgui.StyleVar_.frame_padding, (4.0, 1.0))
        imgui.push_style_var(imgui.StyleVar_.item_spacing, (8.0, 3.0))
        visible, _ = imgui.begin("Parameters", None, flags)
        if visible:
            imgui.push_item_width(150)
            fields = {s: {f.name: f for f in cls.fields()} for s, cls in STAGES.items()}
            for s, name, label in TOP:
                params = self._field(params, s, fields[s][name], label, f"top.{name}",
                                     editable_size)
            stage = self._stage_combo(stage, stage_names)
            params = self._style_combo(params)
            if imgui.button(registry.button("defaults")):
                actions.add("defaults")
            imgui.same_line()
            if imgui.button(registry.button("reset_view")):
                actions.add("reset_view")
            imgui.separator()
            for s, cls in STAGES.items():
                if self.expand_all:
                    imgui.set_next_item_open(True, imgui.Cond_.always)
                if imgui.collapsing_header(f"{s}##stage"):
                    for f in cls.fields():
                        params = self._field(params, s, f, f.name, f"{s}.{f.name}",
                                             editable_size)
                    if imgui.small_button(f"defaults##{s}"):
                        params = params.replace(**{s: cls()})
            if self.expand_all:
                imgui.set_next_item_open(True, imgui.Cond_.always)
            params = self.objects.draw(params, list(items), self._record)
            imgui.separator()
            actions |= self._files()
            imgui.pop_item_width()
        imgui.end()
        imgui.pop_style_var(2)
        return PanelResult(params, stage, actions)

    def _style_combo(self, params: ChainParams) -> ChainParams:
        """The named styles (docs/lines.md): choosing one sets its look, keeping the camera,
        the output, the sprite and LOD settings, the objects and where lighting runs."""
        known = list(style_names())
        if self._style_of[0] is not params and self._style_of[0] != params:
            self._style_of = (params, matching_style(params))
        current = self._style_of[1]
        items = known + ([] if current else ["(custom)"])
        idx = known.index(current) if current else len(items) - 1
        changed, idx = imgui.combo("style##style", idx, items)
        self._record("style")
        _tooltip("a named parameter set (docs/lines.md): the look's parameters; explicit "
                 "changes after it are kept until another style is chosen")
        if changed and idx < len(known):
            params = switch_style(params, known[idx])
        return params

    def _stage_combo(self, stage: str, stage_names) -> str:
        names = list(stage_names)
        idx = names.index(stage) if stage in names else len(names) - 1
        changed, idx = imgui.combo("stage view##stage_view", idx, names)
        self._record("stage_view")
        _tooltip("which intermediate stage of the chain the window shows (V / Shift+V)")
        if names[idx] != "final":
            _, self.stage_range = imgui.drag_float2("value range##stage_range",
                                                    self.stage_range, 0.01)
            _tooltip("stage values mapped to black..white")
        return names[idx]

    def _sprite_formats(self) -> None:
        """One checkbox per sprite format (docs/sprites.md) and one for --trim."""
        for i, name in enumerate(FORMATS):
            if i % 3:
                imgui.same_line()
            on, new = imgui.checkbox(f"{name}##spritefmt", name in self.sprite_formats)
            self._record(f"sprite_format_{name}", label_right=False)
            _tooltip(TIPS[name])
            if on:
                chosen = [f for f in FORMATS if (f == name and new)
                          or (f != name and f in self.sprite_formats)]
                self.sprite_formats = chosen
        _, self.sprite_trim = imgui.checkbox("trim##spritetrim", self.sprite_trim)
        self._record("sprite_trim", label_right=False)
        _tooltip("cut every frame to its opaque pixels (atlas spriteSourceSize / sourceSize)")

    def _files(self) -> set[str]:
        actions = set()
        if imgui.button(registry.button("screenshot")):
            actions.add("screenshot")
        self._record("screenshot", label_right=False)
        imgui.same_line()
        imgui.push_item_width(80)
        _, self.screenshot_scale = imgui.slider_int("upscale##shot", self.screenshot_scale, 1, 8)
        imgui.pop_item_width()
        _tooltip("nearest-neighbour integer upscale of the screenshot")
        imgui.same_line()
        if imgui.checkbox("watch##watch", self.watch)[0]:
            actions.add("toggle_watch")
        self._record("watch", label_right=False)
        _tooltip("watch the model file: reload the model when it or a file it references (.bin, "
                 "textures, .mtl, MODEL.pixelview.json) changes on disk; the camera and the "
                 "parameters stay (--watch)")
        if imgui.button(registry.button("freeze_palette")):
            actions.add("freeze_palette")
        self._record("freeze_palette", label_right=False)
        _tooltip("fit dither.auto_colors colours to this frame, save them as a .hex file beside "
                 "the screenshots and use it as dither.palette")
        imgui.same_line()
        if imgui.button(registry.button("export_sprites")):
            actions.add("export_sprites")
        self._record("export_sprites", label_right=False)
        _tooltip("render the model from sprites.directions x sprites.pitches views into the "
                 "formats ticked below (+ buffers with output.buffers) beside the screenshots")
        self._sprite_formats()
        _, self.preset_path = imgui.input_text("preset##path", self.preset_path)
        if imgui.button(registry.button("save_preset_path")):
            actions.add("save_preset_path")
        imgui.same_line()
        if imgui.button(registry.button("load_preset_path")):
            actions.add("load_preset_path")
        imgui.same_line()
        if imgui.button(registry.button("load_preset")):
            actions.add("load_preset")
        self._record("browse", label_right=False)
        return actions
