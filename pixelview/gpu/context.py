"""The OpenGL context, what it can do, and who owns which GPU object.

A ``GPU`` is created once (headless through EGL, or around a window's context) and passed
explicitly to every pass; nothing in pixelview reaches a global context.
"""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager

import moderngl
import numpy as np

from ..color import srgb_decode
from ..errors import GPUError
from .shaders import ShaderLibrary

_BYTES = {"f1": 1, "u1": 1, "i1": 1, "f2": 2, "u2": 2, "i2": 2, "f4": 4, "u4": 4, "i4": 4}


#: Debian packages that bring a headless OpenGL context (libglvnd's EGL, Mesa's EGL vendor
#: library, Mesa's drivers with llvmpipe) and a window's (GLX, and Xvfb where no desktop runs).
HEADLESS_PACKAGES = ("libegl1", "libegl-mesa0", "libgl1-mesa-dri")
WINDOW_PACKAGES = ("libgl1", "libglx-mesa0", "libgl1-mesa-dri")


def window_error(exc: BaseException) -> GPUError:
    """The one-line error for a viewer window that could not be opened (no X display, or no
    OpenGL 3.3 on it)."""
    first = (str(exc).strip().splitlines() or [""])[0][:160]
    display = os.environ.get("DISPLAY")
    if "display" in first.lower() or "Display" in type(exc).__name__ or not display:
        where = f"DISPLAY={display!r} cannot be opened" if display else "DISPLAY is not set"
        return GPUError(f"no display for the viewer window ({where}: {type(exc).__name__}"
                        f"{': ' + first if first else ''}); run it on a desktop, or headless "
                        "under Xvfb (Debian: xvfb xauth; 'xvfb-run pixelview'); 'pixelview "
                        "render' needs no display")
    return GPUError(f"no OpenGL 3.3 context for the viewer window on DISPLAY={display!r} "
                    f"({type(exc).__name__}{': ' + first if first else ''}); the window needs "
                    f"GLX and Mesa's drivers (Debian: {' '.join(WINDOW_PACKAGES)})")


class _StderrCapture:
    """Collects what C code writes to file descriptor 2 during a block (Mesa prints its driver
    failures there), so a failed context creation is reported as our one line."""

    def __enter__(self):
        self.lines: list[str] = []
        sys.stderr.flush()
        self._read, write = os.pipe()       # a pipe, not a file: nothing is opened on disk
        os.set_blocking(write, False)       # past 64 KiB Mesa's writes fail, never block
        self._saved = os.dup(2)
        os.dup2(write, 2)
        os.close(write)
        return self

    def __exit__(self, *exc):
        os.dup2(self._saved, 2)             # the pipe's last write end closes here
        os.close(self._saved)
        with os.fdopen(self._read, "rb") as f:
            text = f.read().decode(errors="replace")
        self.lines = [" ".join(ln.split()) for ln in text.splitlines() if ln.strip()]
        return False


_current: list = [None]   # the standalone GPU whose context is current (we switch them all)


class _Activation:
    def __init__(self, gpu: "GPU") -> None:
        self.gpu = gpu
        self.prev = None

    def __enter__(self):
        g = self.gpu
        if g._own and _current[0] is not g:
            self.prev = _current[0]
            g.ctx.__enter__()          # make current (never paired with __exit__: see above)
            _current[0] = g
        return g

    def __exit__(self, *exc):
        if self.prev is not None and not self.prev._released:
            self.prev.ctx.__enter__()
            _current[0] = self.prev
        return False


class ResourceTracker:
    """Counts the bytes of the textures and buffers alive on one GPU, by owner."""

    def __init__(self) -> None:
        self._live: dict[int, tuple[str, int]] = {}

    def add(self, obj, owner: str, nbytes: int) -> None:
        self._live[id(obj)] = (owner, int(nbytes))

    def remove(self, obj) -> None:
        self._live.pop(id(obj), None)

    @property
    def bytes(self) -> int:
        return sum(n for _, n in self._live.values())

    @property
    def count(self) -> int:
        return len(self._live)

    def by_owner(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for owner, n in self._live.values():
            out[owner] = out.get(owner, 0) + n
        return out


class Resources:
    """The GPU objects of one owner (a pass, a scene upload). ``release()`` frees them all.

    Every texture, framebuffer, buffer and vertex array a pass creates goes through one of these,
    so that a resize or a model change releases exactly what it created.
    """

    def __init__(self, gpu: "GPU", owner: str) -> None:
        self.gpu = gpu
        self.owner = owner
        # id -> object, in creation order (a dict: releasing one object is O(1), releasing all
        # of n objects O(n); a list's remove() made a 20,000-node scene take 40 s to free)
        self._objs: dict[int, object] = {}
        self.targets: list = []   # the passes' Targets made from these resources

    def _keep(self, obj, nbytes: int = 0):
        self._objs[id(obj)] = obj
        if nbytes:
            self.gpu.tracker.add(obj, self.owner, nbytes)
        return obj

    def texture(self, size, components: int, dtype: str = "f1", data=None, *,
                filter=moderngl.NEAREST, internal_format=None) -> moderngl.Texture:
        w, h = int(size[0]), int(size[1])
        tex = self.gpu.ctx.texture((w, h), components, data=data, dtype=dtype,
                                   internal_format=internal_format)
        tex.filter = (filter, filter)
        tex.repeat_x = False
        tex.repeat_y = False
        return self._keep(tex, w * h * components * _BYTES[dtype])

    def depth_texture(self, size) -> moderngl.Texture:
        tex = self.gpu.ctx.depth_texture((int(size[0]), int(size[1])))
        return self._keep(tex, int(size[0]) * int(size[1]) * 4)

    def buffer(self, data=None, reserve: int = 0, dynamic: bool = False) -> moderngl.Buffer:
        buf = self.gpu.ctx.buffer(data, reserve=reserve, dynamic=dynamic)
        return self._keep(buf, buf.size)

    def framebuffer(self, color_attachments=(), depth_attachment=None) -> moderngl.Framebuffer:
        return self._keep(self.gpu.ctx.framebuffer(color_attachments, depth_attachment))

    def vertex_array(self, program, content, index_buffer=None) -> moderngl.VertexArray:
        return self._keep(self.gpu.ctx.vertex_array(program, content, index_buffer=index_buffer))

    def query(self, **kw) -> moderngl.Query:
        return self._keep(self.gpu.ctx.query(**kw))

    def release(self, obj=None) -> None:
        """Release one object, or (no argument) everything this owner holds."""
        if obj is None:
            for t in self.targets:       # their textures go with everything else
                t.texture = t.fbo = None
        if obj is not None:
            objs = [obj]
            self._objs.pop(id(obj), None)
        else:
            objs = list(reversed(self._objs.values()))   # newest first (a VAO before its
            self._objs.clear()                           # buffers)
        for o in objs:
            self.gpu.tracker.remove(o)
            if isinstance(o, moderngl.Framebuffer) and self.gpu.ctx.fbo is o \
                    and o is not self.gpu._scratch_fbo:
                # moderngl rebinds the framebuffer it bound last when it creates the next one:
                # a released one is GL_INVALID_OPERATION then (a pipeline or a viewer target
                # released while bound); park on the scratch framebuffer first
                self.gpu.scratch_framebuffer().use()
            if hasattr(o, "release"):   # moderngl Query objects have no release()
                o.release()

    def __len__(self) -> int:
        return len(self._objs)


class GPU:
    """An OpenGL context and its capabilities.

    ``max_version`` caps the GL version the chain may use (e.g. 330 forces the OpenGL 3.3 core
    path, as on macOS, on a context that could do more): shaders are then compiled as GLSL 330
    and no compute shader is used.
    """

    def __init__(self, ctx: moderngl.Context, max_version: int | None = None,
                 own_context: bool = False) -> None:
        if ctx.version_code < 330:
            raise GPUError(f"OpenGL 3.3 core is needed, this context is {ctx.version_code}")
        self.ctx = ctx
        self.version = min(ctx.version_code, max_version or ctx.version_code)
        self.tracker = ResourceTracker()
        self.shaders = ShaderLibrary(self)
        self._own = own_context
        self._shared = Resources(self, "shared")
        self._srgb_lut = None
        self._scratch_fbo = None
        self._released = False
        self.frame_index = 0      # counts the chain's frames (Target.used, sweep_targets)
        # ``observer(fullscreen, fbo, textures)`` before every fullscreen draw on this GPU (the
        # benchmark counts the bytes each pass moves, ``observe``); none costs nothing
        self.draw_observers: tuple = ()
        if own_context:
            _current[0] = self   # moderngl makes a new standalone context current

    @contextmanager
    def observe(self, observer):
        """Call ``observer(fullscreen, fbo, textures)`` before every fullscreen draw inside."""
        self.draw_observers = self.draw_observers + (observer,)
        try:
            yield observer
        finally:
            self.draw_observers = tuple(o for o in self.draw_observers if o is not observer)

    @classmethod
    def headless(cls, max_version: int | None = None) -> "GPU":
        """A standalone context through EGL (no display needed), else through the X display.
        Neither: :class:`GPUError` with one line naming what is missing and the Debian
        packages that bring it (:data:`HEADLESS_PACKAGES`)."""
        errors = []
        for kw in ({"backend": "egl"}, {}):
            with _StderrCapture() as said:     # Mesa's own "libGL error: ..." lines
                try:
                    ctx = moderngl.create_context(standalone=True, require=330, **kw)
                except Exception as e:  # noqa: BLE001 - reported below as one line
                    ctx = None
                    first = (str(e).strip().splitlines() or [type(e).__name__])[0]
            if ctx is None:
                extra = [ln for ln in said.lines if "failed to load driver" in ln][:1]
                errors.append(f"{'EGL' if kw else 'X11/GLX'}: {first}"
                              + "".join(f" ({x})" for x in extra))
                continue
            for line in said.lines:        # a context was made: what Mesa said goes on
                print(line, file=sys.stderr)
            return cls(ctx, max_version=max_version, own_context=True)
        raise GPUError(f"no OpenGL 3.3 context could be made ({'; '.join(errors)}); headless "
                       f"rendering needs Mesa's EGL and drivers (Debian: "
                       f"{' '.join(HEADLESS_PACKAGES)})")

    @property
    def compute(self) -> bool:
        """Compute shaders and SSBOs (OpenGL 4.3)."""
        return self.version >= 430

    @property
    def glsl_version(self) -> int:
        return 430 if self.compute else 330

    def activate(self):
        """Make this context current for a block (a context manager).

        Several standalone contexts can live in one process (e.g. a GL 4.5 and a forced GL 3.3
        one in the tests); GL calls go to the current one, so every entry point of the chain
        activates its GPU. On exit the previously current GPU is made current again (moderngl's
        own ``with ctx`` leaves no context current on exit, so it is not used for nesting). A
        window's context is always current: nothing to do then."""
        return _Activation(self)

    def resources(self, owner: str) -> Resources:
        return Resources(self, owner)

    def srgb_decode_lut(self) -> moderngl.Texture:
        """256 x 1 R32F: srgb_decode(q / 255) for every 8-bit code q, computed in float64.

        Hardware sRGB decoding is not exact (llvmpipe's is off by up to 1.2e-3), so the chain
        stores colours as 8-bit codes and decodes them through this table (common/srgb.glsl)."""
        if self._srgb_lut is None:
            lin = srgb_decode(np.arange(256, dtype=np.float64) / 255.0)
            self._srgb_lut = self._shared.texture((256, 1), 1, "f4",
                                                  data=lin.astype(np.float32).tobytes())
        return self._srgb_lut

    def scratch_framebuffer(self) -> moderngl.Framebuffer:
        """A 1 x 1 framebuffer that lives as long as the GPU: bound for work that draws no
        pixel (transform feedback) on a headless context, which has no default framebuffer.
        It is never released while bound (moderngl rebinds the last framebuffer it bound, and
        a released one is a GL error then)."""
        if self._scratch_fbo is None:
            self._scratch_fbo = self._shared.framebuffer([self._shared.texture((1, 1), 4)])
        return self._scratch_fbo

    def info(self) -> dict:
        i = self.ctx.info
        return {"renderer": i.get("GL_RENDERER", "?"), "vendor": i.get("GL_VENDOR", "?"),
                "version": i.get("GL_VERSION", "?"), "used_version": self.version}

    def check_error(self, where: str = "") -> None:
        err = self.ctx.error
        if err != "GL_NO_ERROR":
            raise GPUError(f"OpenGL error {err} {where}".strip())

    def finish(self) -> None:
        self.ctx.finish()

    def release(self) -> None:
        if self._released:
            return
        with self.activate():
            self._shared.release()
            self._srgb_lut = None
            self._scratch_fbo = None
            self.shaders.release()
        self._released = True
        if self._own:
            if _current[0] is self:
                _current[0] = None
            self.ctx.release()


_F32_MAX = float(np.finfo(np.float32).max)


def float32(a) -> np.ndarray:
    """``a`` as float32 for a uniform or buffer, values beyond float32's range clamped to it
    (numpy's cast would make them Inf and print a RuntimeWarning; NaN stays NaN). Geometry is
    kept within range where it enters (``scene.mesh.MAX_COORDINATE``), so this is the last
    guard, not the rule."""
    return np.clip(np.asarray(a, dtype=np.float64), -_F32_MAX, _F32_MAX).astype(np.float32)


def read_texture(tex: moderngl.Texture, components: int | None = None,
                 dtype: str | None = None) -> np.ndarray:
    """Read a chain texture back as a numpy array (H x W [x C]); row 0 = image top."""
    comps = components or tex.components
    dt = dtype or tex.dtype
    np_dt = {"f1": np.uint8, "f2": np.float16, "f4": np.float32, "u1": np.uint8, "u2": np.uint16,
             "u4": np.uint32, "i4": np.int32}[dt]
    raw = tex.read(alignment=1)
    arr = np.frombuffer(raw, dtype=np_dt).reshape(tex.height, tex.width, tex.components)
    arr = arr[..., :comps]
    return arr[..., 0] if comps == 1 else arr
