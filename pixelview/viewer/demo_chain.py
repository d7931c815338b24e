"""DemoChain: a STAND-IN for ``pixelview.pipeline.Pipeline`` until the real chain lands.

It has the real chain's interface (``set_scene``, ``render(params) -> Frame``, ``stage_names``,
``release``) and renders a procedural test pattern with two shaders: a ray-traced checker sphere
orbited by ``params.camera`` and lit by ``params.lighting`` (``shaders/viewer/demo_lit.frag``),
then PixelSize blocks, outlines and a Bayer dither (``demo_final.frag``). The sphere's colour
follows the loaded scene (a hash of its source path), so a load is visible; the scene's vertices
are uploaded to a buffer so that model changes allocate and release GPU memory as the real
upload will. It is not the paper's chain and is not meant to be.

``load_demo_scene`` is the matching stand-in for ``pixelview.scene.load.load_scene``: trimesh
reads the file into a one-item ``Scene``; any failure is a one-line ``LoadError``.
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..errors import LoadError
from ..gpu.context import read_texture
from ..scene.model import DrawItem, Scene


@dataclass
class DemoFrame:
    """What ``Pipeline.render`` returns, for the demo chain."""

    final: moderngl.Texture
    stages: dict
    timings: dict = field(default_factory=dict)
    triangles: int = 0
    lights: int = 0
    size: tuple = (0, 0)

    def stage_texture(self, name: str) -> moderngl.Texture:
        if name not in self.stages:
            raise KeyError(f"no stage {name!r}; stages: {', '.join(self.stages)}")
        return self.stages[name]

    def read(self, name: str = "final") -> np.ndarray:
        return read_texture(self.stage_texture(name))


class DemoChain:
    """Procedural stand-in for the render chain (see the module docstring)."""

    stage_names = ("lit", "depth", "final")

    def __init__(self, gpu) -> None:
        self.gpu = gpu
        self.targets = gpu.resources("demo chain targets")
        self.scene_res = gpu.resources("demo chain scene")
        self.lit_prog = gpu.shaders.program("viewer/fullscreen.vert", "viewer/demo_lit.frag")
        self.final_prog = gpu.shaders.program("viewer/fullscreen.vert", "viewer/demo_final.frag")
        self._vaos = gpu.resources("demo chain programs")
        self.lit_vao = self._vaos.vertex_array(self.lit_prog, [])
        self.final_vao = self._vaos.vertex_array(self.final_prog, [])
        self.scene: Scene | None = None
        self._size: tuple[int, int] | None = None
        self._tex: dict[str, moderngl.Texture] = {}
        self._fbo: dict[str, moderngl.Framebuffer] = {}

    def set_scene(self, scene: Scene | None) -> None:
        """Upload the scene (its vertex positions) and release the previous upload."""
        self.scene_res.release()
        self.scene = scene
        if scene is not None and scene.items:
            data = np.concatenate([i.positions for i in scene.items]).astype("f4")
            self.scene_res.buffer(data.tobytes())

    def _allocate(self, size: tuple[int, int]) -> None:
        if size == self._size:
            return
        self.targets.release()
        t = self.targets
        self._tex = {"lit": t.texture(size, 4), "depth": t.texture(size, 1, "f4"),
                     "final": t.texture(size, 4)}
        self._fbo = {"lit": t.framebuffer([self._tex["lit"], self._tex["depth"]]),
                     "final": t.framebuffer([self._tex["final"]])}
        self._size = size

    def _base_color(self) -> tuple[float, float, float]:
        if self.scene is None:
            return (0.85, 0.55, 0.3)
        h = zlib.crc32(self.scene.source.encode("utf-8", "replace")) / 2**32
        k = np.array([0.0, 1.0 / 3.0, 2.0 / 3.0])
        rgb = 0.5 + 0.45 * np.cos(2 * np.pi * (h + k))
        return tuple(float(c) for c in rgb)

    def render(self, params) -> DemoFrame:
        size = (int(params.output.size[0]), int(params.output.size[1]))
        self._allocate(size)
        ctx = self.gpu.ctx
        cam, li, px, di = params.camera, params.lighting, params.pixelate, params.dither
        timings = {}

        t0 = time.perf_counter()
        u = self.lit_prog
        u["size"] = size
        for name in ("yaw", "pitch", "fov"):
            u[name] = float(getattr(cam, name))
        u["distance_factor"] = float(cam.distance)
        u["pan"] = (float(cam.pan_x), float(cam.pan_y))
        u["ortho"] = cam.projection == "orthographic"
        u["background"] = tuple(params.output.background)
        u["base_color"] = self._base_color()
        u["lights"] = int(li.lights)
        for name in ("N", "I", "Ks", "M", "beta", "Ip", "ambient"):
            u[name] = float(getattr(li, name))
        u["normalize_lights"] = bool(li.normalize)
        u["half_lambert"] = bool(li.half_lambert)
        self._fbo["lit"].use()
        self._fbo["lit"].viewport = (0, 0) + size
        self.lit_vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.finish()
        t1 = time.perf_counter()
        timings["lit"] = (t1 - t0) * 1e3

        f = self.final_prog
        self._tex["lit"].use(0)
        self._tex["depth"].use(1)
        f["lit"], f["depth"] = 0, 1
        f["pixel_size"] = int(px.pixel_size)
        f["dither_size"] = int(di.dither_size)
        f["levels"] = int(di.levels)
        f["dither_on"] = di.mode != "none"
        f["outline"] = bool(px.outline)
        f["outline_color"] = tuple(px.outline_color)
        self._fbo["final"].use()
        self._fbo["final"].viewport = (0, 0) + size
        self.final_vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.finish()
        timings["final"] = (time.perf_counter() - t1) * 1e3

        tris = self.scene.triangle_count if self.scene is not None else 0
        return DemoFrame(final=self._tex["final"], stages=dict(self._tex), timings=timings,
                         triangles=tris, lights=int(li.lights), size=size)

    def release(self) -> None:
        self.targets.release()
        self.scene_res.release()
        self._vaos.release()
        self._tex, self._fbo, self._size = {}, {}, None


def load_demo_scene(path) -> Scene:
    """Stand-in for ``pixelview.scene.load.load_scene``: one mesh through trimesh."""
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as e:  # noqa: BLE001 - every parser failure becomes one LoadError line
        raise LoadError(path, f"{type(e).__name__}: {e}" if str(e) else type(e).__name__) from None
    faces = getattr(mesh, "faces", None)
    if faces is None or len(faces) == 0:
        raise LoadError(path, "no triangles")
    pos = np.asarray(mesh.vertices, dtype=np.float64)
    centre = 0.5 * (pos.min(axis=0) + pos.max(axis=0))
    transform = np.eye(4)
    transform[:3, 3] = centre
    item = DrawItem(name=str(path), positions=(pos - centre).astype(np.float32),
                    normals=np.asarray(mesh.vertex_normals, dtype=np.float32),
                    indices=np.asarray(faces, dtype=np.uint32), transform=transform)
    return Scene(items=[item], source=str(path))
