"""pixelview as a library, for pipelines and notebooks (docs/library.md).

    import pixelview

    img = pixelview.render("hero.glb", size=(320, 180), pixel_size=4, palette="pico8")
    sheet = pixelview.sprite_sheet("hero.glb", "out/hero.png", directions=8, sprite_size=64,
                              clips="Walk", fps=12, formats=["png", "aseprite"])

    with pixelview.Renderer() as r:          # one GL context for many calls
        a = r.render("a.glb", pixel_size=3)
        b = r.render("b.obj", palette="gameboy")

Parameters are the schema's (``pixelview/params.py``): a field name where it is unique across
the stages (``pixel_size=4``), ``stage.field`` as a key (``**{"dither.mode": "none"}``) or a
stage's mapping (``dither={"mode": "none"}``), per-object settings as ``objects={name: {...}}``; every value is checked by the schema itself, so
a value out of range raises the :class:`~pixelview.errors.ParamError` whose message the CLI
prints. A :class:`Renderer` owns its GL context (made on construction, released by ``close``
or the ``with`` block) and its pipeline; nothing is kept between Renderers, so several live
side by side in one process. The module functions make a Renderer per call.
"""

from __future__ import annotations

import dataclasses
import difflib
import os
import tempfile
import warnings
from collections.abc import Mapping, Sequence
from numbers import Integral, Real
from pathlib import Path

import numpy as np

from .errors import ParamError, PixelviewError, PixelviewWarning
from .sprites.export.formats import parse_formats, write_formats
from .image_files import check_output_folder, image_format
from .sprites.sheet import Sheet
from .sprites.trim import trimmed
from .gpu.context import GPU
from .headless import HEADLESS, final_image
from .params import STAGES, ChainParams
from .params_objects import ObjectParams
from .params_cli import parse_color, parse_size
from .chain.pipeline import Pipeline
from .presets import load_preset
from .scene.readers.load import load_scene
from .sprites.render import SPRITE_DEFAULTS, model_sheet
from .styles import SPRITES_DEFAULT, apply_style
from .chain.visibility import empty_frame_warning

__all__ = ["Renderer", "parameters", "render", "sprite_sheet", "write_sheet"]


def _fields() -> dict:
    """{stage: {field name: dataclasses.Field}}."""
    return {s: {f.name: f for f in cls.fields()} for s, cls in STAGES.items()}


def _stages_of(name: str, fields: dict) -> list:
    return [s for s, fs in fields.items() if name in fs]


def _key(key: str, fields: dict) -> tuple[str, str]:
    """(stage, field) of a keyword: ``stage.field`` or a field name unique across stages."""
    if "." in key:
        stage, name = key.split(".", 1)
        if stage not in fields:
            raise ParamError(f"unknown parameter group {stage!r} in {key!r} (groups: "
                             f"{', '.join(fields)})")
        if name not in fields[stage]:
            near = difflib.get_close_matches(name, list(fields[stage]), 1)
            raise ParamError(f"unknown parameter {key!r}"
                             + (f" (did you mean '{stage}.{near[0]}'?)" if near else ""))
        return stage, name
    stages = _stages_of(key, fields)
    if len(stages) > 1:
        raise ParamError(f"parameter {key!r} is in several groups: write "
                         f"{' or '.join(f'{s}.{key}' for s in stages)}")
    if not stages:
        every = [n for fs in fields.values() for n in fs]
        near = difflib.get_close_matches(key, every, 1)
        raise ParamError(f"unknown parameter {key!r}"
                         + (f" (did you mean {near[0]!r}?)" if near else ""))
    return stages[0], key


def _value(stage: str, f, v):
    """``v`` as the type the schema field holds (its default's), or ParamError."""
    default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
    what = f"{stage}.{f.name}"
    if isinstance(default, bool):
        if isinstance(v, (bool, np.bool_)):
            return bool(v)
        raise ParamError(f"{what} must be true or false, not {v!r}")
    if isinstance(default, int):
        if isinstance(v, Integral) and not isinstance(v, (bool, np.bool_)):
            return int(v)
        raise ParamError(f"{what} must be an integer, not {v!r}")
    if isinstance(default, float):
        if isinstance(v, Real) and not isinstance(v, (bool, np.bool_)):
            return float(v)
        raise ParamError(f"{what} must be a number, not {v!r}")
    if isinstance(default, str):
        if isinstance(v, (str, os.PathLike)):
            return os.fspath(v)
        raise ParamError(f"{what} must be text, not {v!r}")
    if isinstance(default, tuple):
        if isinstance(v, str):
            try:
                return parse_size(v) if f.name == "size" else parse_color(v)
            except Exception as e:  # noqa: BLE001 - argparse's type error: one line
                raise ParamError(f"{what}: {e}") from None
        kind = Integral if all(isinstance(x, int) for x in default) else Real
        if (isinstance(v, (Sequence, np.ndarray)) and len(v) == len(default)
                and all(isinstance(x, kind) and not isinstance(x, bool) for x in v)):
            return tuple(int(x) if kind is Integral else float(x) for x in v)
        raise ParamError(f"{what} must be {len(default)} "
                         f"{'integers' if kind is Integral else 'numbers'}, not {v!r}")
    return v


def parameters(base: ChainParams | None = None, preset=None, **changes) -> ChainParams:
    """``base`` (default: the defaults, or the ``preset`` file's parameters: a .json preset
    or a pixelview PNG) with ``changes`` applied, each checked by the schema (ParamError)."""
    if preset is not None:
        base = load_preset(preset)
    params = base if base is not None else ChainParams()
    fields = _fields()
    per_stage: dict = {}
    for key, v in changes.items():
        if key == "objects":                 # per-object settings: {name: {setting: value}}
            params = _with_objects(params, v)
            continue
        if key in fields:
            if not isinstance(v, Mapping):
                raise ParamError(f"{key} must map its parameters to values "
                                 f"({key}={{'name': value}}), not {v!r}")
            items = [(f"{key}.{k}", x) for k, x in v.items()]
        else:
            items = [(key, v)]
        for k, x in items:
            stage, name = _key(k, fields)
            per_stage.setdefault(stage, {})[name] = _value(stage, fields[stage][name], x)
    for stage, kv in per_stage.items():
        params = params.set(stage, **kv)
    return params


def _with_objects(params: ChainParams, objects) -> ChainParams:
    """``params`` with the per-object entries of ``objects`` ({object name: {setting: value}}
    as a preset's ``objects``, docs/objects.md) set: each replaces the model file's settings
    of that object."""
    if not isinstance(objects, Mapping):
        raise ParamError(f"objects must map object names to settings, not {objects!r}")
    for name, o in objects.items():
        if not isinstance(o, Mapping):
            raise ParamError(f"objects.{name} must map settings to values, not {o!r}")
        try:
            params = params.set_object(str(name), ObjectParams.from_dict(dict(o)))
        except (TypeError, ParamError) as e:
            raise ParamError(f"objects.{name}: {e}") from None
    return params


class Renderer:
    """A GL context and a pipeline for many renders (``with Renderer() as r: ...``).

    ``gl_version``: cap the GL version (330: the OpenGL 3.3 path); ``limits``: the loader's
    bounds (``scene.limits.LoadLimits``; None: the defaults); ``warn(text)``: what gets a
    model's warnings (default: :class:`~pixelview.errors.PixelviewWarning` through Python's
    ``warnings``)."""

    def __init__(self, gl_version: int | None = None, limits=None, warn=None) -> None:
        self.limits = limits
        self._warn = warn
        self.gpu = GPU.headless(max_version=gl_version)
        self.pipeline = Pipeline(self.gpu)
        self._closed = False

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Release the pipeline's GPU objects and the context (idempotent)."""
        if not self._closed:
            self._closed = True
            with self.gpu.activate():
                self.pipeline.release()
            self.gpu.release()

    def _check_open(self) -> None:
        if self._closed:
            raise PixelviewError("this Renderer is closed")

    def _say(self, text: str) -> None:
        if self._warn is not None:
            self._warn(text)
        else:
            warnings.warn(text, PixelviewWarning, stacklevel=4)

    def render(self, model, *, params: ChainParams | None = None, preset=None,
               **changes) -> np.ndarray:
        """``model`` (a glTF / GLB / OBJ / PLY / STL path) through the chain: H x W x 4 uint8,
        row 0 at the top (alpha 255 unless ``transparent``): the pixels ``pixelview render``
        writes."""
        self._check_open()
        p = parameters(params, preset, **changes)
        scene = load_scene(model, self.limits)
        with self.gpu.activate():
            self.pipeline.set_scene(scene)
            frame = self.pipeline.render(p, HEADLESS)
            image = np.array(final_image(frame))
            empty = empty_frame_warning(frame, scene)
        for w in list(scene.warnings) + list(scene.errors) + ([empty] if empty else []):
            self._say(f"{Path(model).name}: {w}")
        return image

    def sprite_sheet(self, model, out=None, *, formats=("png",), trim: bool = False,
                scale: int = 1, params: ChainParams | None = None, preset=None,
                style: str | None = None, **changes) -> Sheet:
        """The sprite sheet of ``model`` (a :class:`~pixelview.sprites.sheet.Sheet`: layers,
        frames, tags, times) with the sprite defaults of ``pixelview sprites`` (orthographic,
        snapped, transparent; the style ``styles.SPRITES_DEFAULT`` unless ``params``, a
        ``preset`` or a ``style`` is given, docs/lines.md); ``trim``: frames cut to their
        opaque pixels. ``out``: also write it there in ``formats`` at ``scale``, the files
        ``pixelview sprites`` writes."""
        if "size" in changes or "output.size" in changes:
            raise ParamError("a sprite's size is sprite_size (output.size follows from it)")
        self._check_open()
        base = parameters(params, preset)
        style = style or (SPRITES_DEFAULT if params is None and preset is None else None)
        if style:
            base = apply_style(style, base)
        p = parameters(base.apply(SPRITE_DEFAULTS), **changes)
        if out is not None:                  # refused before anything renders, as the CLI
            _check_output(out, formats)
        with self.gpu.activate(), tempfile.TemporaryDirectory() as tmp:
            hex_path = (Path(tmp) / "sheet.hex" if out is None
                        else Path(out).with_suffix(".hex"))
            sheet = model_sheet(self.pipeline, model, p, hex_path, self._say, self.limits)
        if trim:
            sheet = trimmed(sheet)
        if out is not None:
            write_formats(sheet, out, p, formats, scale)
        return sheet


def render(model, *, gl_version: int | None = None, limits=None, **kw) -> np.ndarray:
    """One render on a context of its own: :meth:`Renderer.render`."""
    with Renderer(gl_version, limits) as r:
        return r.render(model, **kw)


def sprite_sheet(model, out=None, *, gl_version: int | None = None, limits=None,
                 **kw) -> Sheet:
    """One sprite sheet on a context of its own: :meth:`Renderer.sprite_sheet`."""
    with Renderer(gl_version, limits) as r:
        return r.sprite_sheet(model, out, **kw)


def _check_output(path, formats) -> None:
    parse_formats(formats)
    image_format(path)
    check_output_folder(path)


def write_sheet(sheet: Sheet, path, formats=("png",), scale: int = 1,
                params: ChainParams | None = None) -> list[Path]:
    """Write ``sheet`` at ``path`` in ``formats`` (``export.formats``: png, aseprite, godot,
    godot3, gif, apng) at ``scale``; ``params``: embedded in the PNG. Returns the paths."""
    _check_output(path, formats)
    return write_formats(sheet, path, params, formats, scale)
