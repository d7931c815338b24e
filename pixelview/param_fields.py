"""How a parameter is declared and checked (the machinery of ``pixelview/params.py``, where every
parameter is defined): ``P(...)``, a dataclass field whose metadata carries its help text,
range or choices and command-line name (read by the CLI, the viewer panel and the docs), and
``Params``, the mixin of every stage's frozen dataclass: validation with one-line
``ParamError`` messages, iteration over the fields, the dict round trip of presets."""

from __future__ import annotations

import dataclasses
from dataclasses import field
from typing import Any, Iterator

from .errors import ParamError

#: most toon bands (the shader's threshold array holds MAX_TOON_BANDS - 1 edges; bounds
#: ``lighting.toon_bands`` and an object's ``toon_bands``)
MAX_TOON_BANDS = 16


def P(default: Any, doc: str, *, lo: float | None = None, hi: float | None = None,
      choices: tuple | None = None, cli: str | None = None, step: float | None = None,
      log: bool = False, group: str | None = None) -> Any:
    """A parameter field: default plus metadata read by the CLI, the panel and the docs.

    ``lo``/``hi`` bound numeric values (inclusive); ``choices`` lists the allowed values;
    ``cli`` overrides the option name (default ``--field-name``); ``log`` asks the panel for a
    logarithmic slider.
    """
    meta = {"doc": doc, "lo": lo, "hi": hi, "choices": choices, "cli": cli, "step": step,
            "log": log, "group": group}
    if isinstance(default, (list, tuple)):
        value = tuple(default)
        return field(default_factory=lambda: value, metadata=meta)
    return field(default=default, metadata=meta)


class Params:
    """Mixin: validation, iteration over fields, dict round trip."""

    def __post_init__(self) -> None:
        self.validate()

    @classmethod
    def fields(cls) -> Iterator[dataclasses.Field]:
        yield from dataclasses.fields(cls)

    def validate(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            m = f.metadata
            if m.get("choices") is not None and v not in m["choices"]:
                raise ParamError(f"{self.stage}.{f.name} must be one of "
                                 f"{', '.join(map(str, m['choices']))}, not {v!r}")
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                if v != v or v in (float("inf"), float("-inf")):
                    raise ParamError(f"{self.stage}.{f.name} must be finite, not {v!r}")
                if m.get("lo") is not None and v < m["lo"]:
                    raise ParamError(f"{self.stage}.{f.name} must be >= {m['lo']}, not {v!r}")
                if m.get("hi") is not None and v > m["hi"]:
                    raise ParamError(f"{self.stage}.{f.name} must be <= {m['hi']}, not {v!r}")
            if isinstance(v, tuple):
                for x in v:
                    if isinstance(x, float) and (x != x or abs(x) == float("inf")):
                        raise ParamError(f"{self.stage}.{f.name} must be finite, not {v!r}")
        self._check()

    def _check(self) -> None:
        """Cross-field checks of a stage; override."""

    @property
    def stage(self) -> str:
        return type(self).__name__.removesuffix("Params").lower()

    def to_dict(self) -> dict:
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    @classmethod
    def from_dict(cls, d: dict):
        known = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for k, v in d.items():
            if k not in known:
                raise ParamError(f"unknown parameter {cls.__name__}.{k}")
            if isinstance(v, list):
                v = tuple(v)
            kwargs[k] = v
        return cls(**kwargs)

    def replace(self, **changes):
        return dataclasses.replace(self, **changes)
