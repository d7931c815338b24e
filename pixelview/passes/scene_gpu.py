"""A Scene on the GPU: vertex buffers with only the attributes each mesh has, sRGB textures with
mipmaps, and one vertex array per (item, shader variant). Created and released on the render
thread; ``release()`` frees everything it uploaded."""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu.context import GPU
from ..scene.model import DrawItem, Scene

GL_SRGB8_ALPHA8 = 0x8C43


class GPUItem:
    def __init__(self, item: DrawItem, vao: moderngl.VertexArray, program: moderngl.Program,
                 texture: moderngl.Texture | None, content: list | None = None) -> None:
        self.item = item
        self.vao = vao
        self.program = program
        self.texture = texture
        self.content = content     # the vertex buffers: levels of detail draw them too


class SceneGPU:
    """Uploads ``scene`` to ``gpu``; draws it into the bound G-buffer."""

    def __init__(self, gpu: GPU, scene: Scene) -> None:
        self.gpu = gpu
        self.scene = scene
        self.res = gpu.resources("scene")
        self.center, self.radius = scene.center_radius()
        self.bounds = scene.bounds()
        self.items: list[GPUItem] = []
        self.lod = None            # SceneLod, made when a frame first asks for levels
        self.last_triangles = 0    # triangles the last draw submitted
        try:
            for item in scene.items:
                self.items.append(self._upload(item))
        except Exception:
            self.res.release()
            raise

    def _upload(self, item: DrawItem) -> GPUItem:
        tex = None
        if item.material.texture is not None and item.uvs is not None:
            img = np.ascontiguousarray(item.material.texture[::-1])  # v = 0 is the bottom row
            h, w = img.shape[:2]
            tex = self.res.texture((w, h), 4, "f1", data=img.tobytes(),
                                   internal_format=GL_SRGB8_ALPHA8)
            tex.build_mipmaps()
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = True
            # no anisotropic filtering: the chain samples a texture once per pixel (or block)
            # and pixelates it; on llvmpipe 4x anisotropy cost 3.7 of 17 ms of the G-buffer
        defines = {"HAS_UV": item.uvs is not None and tex is not None,
                   "HAS_COLOR": item.colors is not None,
                   "HAS_TEXTURE": tex is not None}
        prog = self.gpu.shaders.program("gbuffer.vert", "gbuffer.frag", defines, pin=True)
        content = [(self.res.buffer(np.ascontiguousarray(item.positions, np.float32)),
                    "3f", "in_position"),
                   (self.res.buffer(np.ascontiguousarray(item.normals, np.float32)),
                    "3f", "in_normal")]
        if defines["HAS_UV"]:
            content.append((self.res.buffer(np.ascontiguousarray(item.uvs, np.float32)),
                            "2f", "in_uv"))
        if defines["HAS_COLOR"]:
            content.append((self.res.buffer(np.ascontiguousarray(item.colors, np.float32)),
                            "4f", "in_color"))
        ibo = self.res.buffer(np.ascontiguousarray(item.indices, np.uint32))
        vao = self.res.vertex_array(prog, content, index_buffer=ibo)
        return GPUItem(item, vao, prog, tex, content)

    def pose(self, items) -> None:
        """New transforms for the uploaded items (``scene.animation.pose``): same order, same
        vertex data; nothing is uploaded again."""
        for g, it in zip(self.items, items):
            g.item = it

    @property
    def triangle_count(self) -> int:
        return self.scene.triangle_count

    def levels(self):
        """The scene's levels of detail (``passes.scene_lod``), built off this thread."""
        if self.lod is None:
            from .scene_lod import SceneLod
            self.lod = SceneLod(self)
        return self.lod

    def draw(self, camera, proj: np.ndarray, lod=None) -> None:
        """Draw every item with ``proj`` (the raster projection) into the bound framebuffer;
        ``lod`` (a ``LodView``) picks each item's level of detail."""
        ctx = self.gpu.ctx
        proj32 = tuple(proj.T.astype(np.float32).ravel())
        self.last_triangles = 0
        for i, g in enumerate(self.items):
            it = g.item
            mv = camera.model_view(it.transform)
            nm = np.linalg.inv(mv[:3, :3]).T
            if not np.all(np.isfinite(nm)):
                continue  # a degenerate (scale 0) transform draws nothing
            p = g.program
            p["u_model_view"].value = tuple(mv.T.astype(np.float32).ravel())
            p["u_normal_matrix"].value = tuple(nm.T.astype(np.float32).ravel())
            p["u_proj"].value = proj32
            p["u_base_color"].value = tuple(float(c) for c in it.material.base_color)
            p["u_object_id"].value = float(it.object_id)
            p["u_alpha_cutoff"].value = (float(it.material.alpha_cutoff)
                                         if it.material.alpha_mode == "MASK" else -1.0)
            if g.texture is not None:
                g.texture.use(0)
                p["u_texture"].value = 0
            # the raster projection flips y, which flips the winding: CCW faces arrive as CW
            ctx.front_face = "ccw" if it.mirrored else "cw"
            if it.material.double_sided:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.cull_face = "back"
            vao, tris = (g.vao, it.triangle_count) if lod is None else lod.pick(i, g, camera)
            vao.render(moderngl.TRIANGLES)
            self.last_triangles += tris
        ctx.disable(moderngl.CULL_FACE)
        ctx.front_face = "ccw"

    def release(self) -> None:
        if self.lod is not None:
            self.lod.release()
            self.lod = None
        self.res.release()
        self.items.clear()
