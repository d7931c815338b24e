"""What every pass shares: owned render targets and a fullscreen fragment program.

A pass owns its output textures (``Target``), re-creates them only when the size changes, and
releases them in ``release()``. ``Fullscreen`` draws one fragment shader over a target; samplers
are bound by name to consecutive texture units.
"""

from __future__ import annotations

from contextlib import contextmanager

import moderngl

from ..errors import GPUError
from ..gpu.context import GPU, Resources


class Target:
    """One owned texture (+ framebuffer), re-allocated when size or format changes.

    Each ``ensure`` stamps the GPU's frame number; ``Pipeline`` frees, after every frame, the
    targets that frame did not use (``sweep_targets``), so GPU memory follows what the current
    parameters need."""

    def __init__(self, res: Resources, components: int, dtype: str,
                 internal_format: int | None = None) -> None:
        self.res = res
        self.components = components
        self.dtype = dtype
        self.internal_format = internal_format
        self.texture: moderngl.Texture | None = None
        self.fbo: moderngl.Framebuffer | None = None
        self.used = -1
        res.targets.append(self)

    def ensure(self, size: tuple[int, int], dtype: str | None = None) -> moderngl.Texture:
        """The texture at ``size`` (and ``dtype``, when given: the format can change)."""
        size = (int(size[0]), int(size[1]))
        self.used = self.res.gpu.frame_index
        if dtype is not None and dtype != self.dtype:
            self.free()
            self.dtype = dtype
        if self.texture is not None and self.texture.size == size:
            return self.texture
        self.free()
        self.texture = self.res.texture(size, self.components, self.dtype,
                                        internal_format=self.internal_format)
        self.fbo = self.res.framebuffer([self.texture])
        return self.texture

    def free(self) -> None:
        if self.fbo is not None:
            self.res.release(self.fbo)
            self.fbo = None
        if self.texture is not None:
            self.res.release(self.texture)
            self.texture = None

    @property
    def size(self) -> tuple[int, int] | None:
        return None if self.texture is None else self.texture.size


def sweep_targets(resources, frame_index: int) -> None:
    """Free the targets of ``resources`` (a list of Resources) not used in ``frame_index``."""
    for res in resources:
        for t in res.targets:
            if t.texture is not None and t.used < frame_index:
                t.free()


FULLSCREEN = "common/fullscreen.vert"
TILES = "common/spans.vert"
#: tile edge in pixels of a masked draw (``TILES``; a 1280 x 720 frame has 80 x 45 tiles)
TILE = 16


class Fullscreen:
    """A fragment shader drawn over a whole target (one triangle, no vertex buffer), or, with
    the ``TILES`` vertex shader, over the tile spans of a ``coverage.Region`` only."""

    def __init__(self, gpu: GPU, res: Resources, fragment: str, defines: dict | None = None,
                 vertex: str = FULLSCREEN) -> None:
        self.gpu = gpu
        self.fragment = fragment
        if vertex == TILES:
            defines = {**(defines or {}), "TILE": TILE}
        self.program = gpu.shaders.program(vertex, fragment, defines)
        self.uniforms = gpu.shaders.interface(vertex, fragment)[1]
        self.vao = res.vertex_array(self.program, [])

    def set(self, name: str, value) -> None:
        """Set a uniform the shader declares (GPUError for one it does not: a misspelt name);
        one the compiler optimised away is skipped."""
        if name not in self.uniforms:
            raise GPUError(f"{self.fragment} declares no uniform {name!r}")
        if name in self.program:
            member = self.program[name]
            if member.dimension == 1 and isinstance(value, (list, tuple)):
                # a float array: the linker may drop trailing unused elements, and a
                # one-element array takes a plain number
                value = tuple(value)[:member.array_length]
                member.value = value if member.array_length > 1 else value[0]
            else:
                member.value = value

    def draw(self, fbo: moderngl.Framebuffer, textures: dict | None = None,
             uniforms: dict | None = None, viewport=None, region=None) -> None:
        """Shade ``fbo``: every pixel, or only ``region``'s tiles (a program built on
        ``TILES``)."""
        if region is not None:
            textures = {**(textures or {}), "u_spans": region.spans}
            uniforms = {**(uniforms or {}), "u_target": tuple(float(v) for v in region.size)}
        for observe in self.gpu.draw_observers:
            observe(self, fbo, textures or {})
        for unit, (name, tex) in enumerate((textures or {}).items()):
            tex.use(unit)
            self.set(name, unit)
        for k, v in (uniforms or {}).items():
            self.set(k, v)
        fbo.use()
        fbo.viewport = viewport or (0, 0) + fbo.size
        self.vao.render(moderngl.TRIANGLES, vertices=3 if region is None else region.vertices)


class Pass:
    """Base: a named owner of GPU objects."""

    name = "pass"

    def __init__(self, gpu: GPU) -> None:
        self.gpu = gpu
        self.res = gpu.resources(self.name)
        self._fullscreen: dict = {}
        gpu.shaders.add_evict_listener(self._on_evict)

    def _on_evict(self, program) -> None:
        """The shader cache is releasing ``program``: drop what this pass built on it."""
        for key, fs in list(self._fullscreen.items()):
            if fs.program is program:
                self.res.release(fs.vao)
                del self._fullscreen[key]

    def fullscreen(self, fragment: str, defines: dict | None = None,
                   tiles: bool = False) -> Fullscreen:
        """The (cached) fullscreen program of ``fragment`` with ``defines``; ``tiles``: the one
        that shades a ``coverage.Region`` (``Fullscreen.draw(..., region=)``)."""
        key = (fragment, tuple(sorted((defines or {}).items())), tiles)
        if key not in self._fullscreen:
            self._fullscreen[key] = Fullscreen(self.gpu, self.res, fragment, defines,
                                               TILES if tiles else FULLSCREEN)
        return self._fullscreen[key]

    def shade(self, fragment: str, defines: dict | None, fbo, textures: dict | None = None,
              uniforms: dict | None = None, region=None) -> None:
        """``fragment`` over the whole of ``fbo``, or over ``region``'s tiles only (the
        caller has cleared the rest to its known value)."""
        self.fullscreen(fragment, defines, tiles=region is not None).draw(
            fbo, textures, uniforms, region=region)

    def release(self) -> None:
        self.gpu.shaders.remove_evict_listener(self._on_evict)
        self.res.release()
        self._fullscreen.clear()


@contextmanager
def depth_test(gpu: GPU, func: str):
    """Depth test ``func`` ('<', '>', '1' = always, ...) inside the block, off after it.

    The chain uses depth buffers as masks: a fullscreen pass drawn with a depth test only
    shades the pixels that pass, and llvmpipe rejects the others in whole blocks before running
    the fragment shader (both sides of a branch always run there, so a mask is the only way to
    make pixels cost nothing)."""
    ctx = gpu.ctx
    ctx.enable(moderngl.DEPTH_TEST)
    ctx.depth_func = func
    try:
        yield
    finally:
        ctx.depth_func = "<"
        ctx.disable(moderngl.DEPTH_TEST)


def mrt_framebuffer(res, cached, *textures, depth=None, depth_write: bool = True):
    """(framebuffer, textures) over ``textures`` (and the ``depth`` attachment): the cached one
    while they are the same texture objects, else a new one (the old released)."""
    key = textures + (depth,)
    if cached is not None and len(cached[1]) == len(key) and \
            all(a is b for a, b in zip(cached[1], key)):
        return cached
    if cached is not None:
        res.release(cached[0])
    fbo = res.framebuffer(list(textures), depth)
    if depth is not None and not depth_write:
        fbo.depth_mask = False
    return fbo, key
