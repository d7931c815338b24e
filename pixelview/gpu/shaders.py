"""Shaders are files, loaded by name.

``shaders/`` (top level of the repository; shipped inside the wheel as ``pixelview/shaders``)
holds one GLSL file per stage and shared includes under ``shaders/common/``. Files carry no
``#version`` line: the library writes the version the context uses, then the defines, then the
file with its ``#include "name"`` lines resolved (once each). A missing file or include fails
loudly. Programs are cached by (files, defines) and released with the library.

A shader's interface is what its files declare (``interface(name)``): the defines it reads
(every upper-case name its text, includes resolved, mentions) and its ``uniform`` declarations.
A define or a uniform a caller passes that the shader does not declare is a ``GPUError``, so a
misspelt name fails loudly instead of compiling a silently different program (a declared
uniform that the compiler optimised away is still skipped quietly).
"""

from __future__ import annotations

import re
from collections import OrderedDict
from pathlib import Path

import moderngl

from ..errors import GPUError

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.M)
_UPPER = re.compile(r"\b[A-Z_][A-Z0-9_]*\b")
_UNIFORM = re.compile(r"\buniform\s+(?:(?:lowp|mediump|highp|layout\s*\([^)]*\))\s+)*"
                      r"\w+\s+(\w+)\s*(?:\[|;|=)")
_UNIFORM_BLOCK = re.compile(r"\buniform\s+(\w+)\s*\{")


def shader_dir() -> Path:
    """The installed shaders (wheel) or the repository's ``shaders/`` (source checkout)."""
    here = Path(__file__).resolve().parent.parent
    for cand in (here / "shaders", here.parent / "shaders"):
        if cand.is_dir():
            return cand
    raise GPUError(f"shader folder not found beside {here}")


def load_source(name: str, root: Path | None = None) -> str:
    """The text of shader ``name`` with every include resolved (each file included once)."""
    root = root or shader_dir()
    seen: set[str] = set()

    def expand(n: str, chain: tuple[str, ...]) -> str:
        path = root / n
        if not path.is_file():
            via = f" (included from {chain[-1]})" if chain else ""
            raise GPUError(f"shader {n!r} not found in {root}{via}")
        if n in seen:
            return f"// {n} already included\n"
        seen.add(n)
        text = path.read_text(encoding="utf-8")
        return _INCLUDE.sub(lambda m: expand(m.group(1), chain + (n,)), text)

    return expand(name, ())


def interface(name: str, root: Path | None = None) -> tuple[frozenset, frozenset]:
    """``(defines, uniforms)`` that shader ``name`` declares (includes resolved): the upper-case
    names its text mentions, and its uniforms and uniform blocks."""
    text = load_source(name, root)
    uniforms = set(_UNIFORM.findall(text)) | set(_UNIFORM_BLOCK.findall(text))
    return frozenset(_UPPER.findall(text)), frozenset(uniforms)


def assemble(name: str, version: int, defines: dict | None = None,
             root: Path | None = None) -> str:
    """The full source: ``#version``, the defines, then the file with includes resolved."""
    lines = [f"#version {version} core" if version >= 330 else f"#version {version}"]
    lines.append(f"#define GLSL_VERSION {version}")
    for k, v in sorted((defines or {}).items()):
        if not re.fullmatch(r"[A-Z_][A-Z0-9_]*", k):
            raise GPUError(f"bad shader define name {k!r}")
        if v is False or v is None:
            continue
        lines.append(f"#define {k}" if v is True else f"#define {k} {v}")
    lines.append(f"#line 1")
    return "\n".join(lines) + "\n" + load_source(name, root)


class ShaderLibrary:
    """Compiles and caches the programs of one GPU, least recently used first out.

    Compile-time defines (light count, PixelSize, ...) make many variants, and each is JIT code
    on a software renderer, so the cache holds at most ``MAX_PROGRAMS``: past that the least
    recently used one is released, after every ``add_evict_listener`` callback has dropped what
    it built on it (a pass's vertex array). ``pin=True`` programs (a scene's, the viewer's) are
    never evicted."""

    MAX_PROGRAMS = 64    # about 1 MiB of JIT code each on llvmpipe (measured); a frame uses ~25

    def __init__(self, gpu) -> None:
        self.gpu = gpu
        self._cache: OrderedDict[tuple, object] = OrderedDict()
        self._pinned: set[tuple] = set()
        self._listeners: list = []
        self._interfaces: dict = {}     # file name -> interface(name): read once

    def interface(self, *files: str) -> tuple[frozenset, frozenset]:
        """The defines and uniforms that the shader ``files`` together declare."""
        for f in files:
            if f not in self._interfaces:
                self._interfaces[f] = interface(f)
        defines = frozenset().union(*(self._interfaces[f][0] for f in files))
        uniforms = frozenset().union(*(self._interfaces[f][1] for f in files))
        return defines, uniforms

    def check_defines(self, defines, *files: str) -> None:
        """GPUError unless every define in ``defines`` is read by one of the shader ``files``."""
        unknown = sorted(set(defines or ()) - self.interface(*files)[0])
        if unknown:
            raise GPUError(f"{' + '.join(files)} reads no define {', '.join(unknown)}")

    def _get(self, key, build, pin: bool):
        if key in self._cache:
            self._cache.move_to_end(key)
        else:
            self._cache[key] = build()
            self._evict()
        if pin:
            self._pinned.add(key)
        return self._cache[key]

    def _evict(self) -> None:
        while len(self._cache) > self.MAX_PROGRAMS:
            key = next((k for k in self._cache if k not in self._pinned), None)
            if key is None:
                return
            prog = self._cache.pop(key)
            for cb in list(self._listeners):
                cb(prog)
            prog.release()

    def add_evict_listener(self, callback) -> None:
        self._listeners.append(callback)

    def remove_evict_listener(self, callback) -> None:
        if callback in self._listeners:
            self._listeners.remove(callback)

    def program(self, vertex: str, fragment: str, defines: dict | None = None,
                pin: bool = False, **kw) -> moderngl.Program:
        key = ("p", vertex, fragment, tuple(sorted((defines or {}).items())),
               tuple(sorted(kw.items())))

        def build():
            self.check_defines(defines, vertex, fragment)
            v = self.gpu.glsl_version
            try:
                return self.gpu.ctx.program(vertex_shader=assemble(vertex, v, defines),
                                            fragment_shader=assemble(fragment, v, defines), **kw)
            except moderngl.Error as e:
                raise GPUError(f"compiling {vertex} + {fragment}: {e}") from None
        return self._get(key, build, pin)

    def feedback(self, vertex: str, varyings: tuple[str, ...], defines: dict | None = None,
                 pin: bool = False) -> moderngl.Program:
        """A vertex-only program whose ``varyings`` are captured by transform feedback, each
        into its own buffer, in that order (GL 3.0)."""
        key = ("f", vertex, tuple(varyings), tuple(sorted((defines or {}).items())))

        def build():
            self.check_defines(defines, vertex)
            try:
                return self.gpu.ctx.program(
                    vertex_shader=assemble(vertex, self.gpu.glsl_version, defines),
                    varyings=list(varyings), varyings_capture_mode="separate")
            except moderngl.Error as e:
                raise GPUError(f"compiling {vertex} (transform feedback): {e}") from None
        return self._get(key, build, pin)

    def compute(self, name: str, defines: dict | None = None,
                pin: bool = False) -> moderngl.ComputeShader:
        if not self.gpu.compute:
            raise GPUError(f"{name} needs compute shaders (OpenGL 4.3)")
        key = ("c", name, tuple(sorted((defines or {}).items())))

        def build():
            self.check_defines(defines, name)
            try:
                return self.gpu.ctx.compute_shader(assemble(name, 430, defines))
            except moderngl.Error as e:
                raise GPUError(f"compiling {name}: {e}") from None
        return self._get(key, build, pin)

    def release(self) -> None:
        for p in self._cache.values():
            p.release()
        self._cache.clear()
        self._pinned.clear()

    def __len__(self) -> int:
        return len(self._cache)

    def variants(self) -> list[tuple[str, ...]]:
        """What is compiled: per cached program, its shader files, then the defines it was
        built with (``NAME`` or ``NAME=value``; off switches left out)."""
        out = []
        for key in self._cache:
            # ("p", vertex, fragment, defines, kw) | ("f", vertex, varyings, defines) |
            # ("c", compute, defines)
            if key[0] == "c":
                files, defines = key[1:2], key[2]
            else:
                files, defines = (key[1:3], key[3]) if key[0] == "p" else (key[1:2], key[3])
            out.append(files + tuple(n if v is True else f"{n}={v}" for n, v in defines
                                     if v is not False and v is not None))
        return out
