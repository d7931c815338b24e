"""A Scene on the GPU: vertex buffers with only the attributes each mesh has, sRGB textures with
mipmaps, and one vertex array per (item, shader variant). Created and released on the render
thread; ``release()`` frees everything it uploaded."""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu.context import GPU, float32
from ..gpu.shaders import assemble
from ..scene.model import DrawItem, Scene, bounding_sphere
from .deform import deformer
from .gbuffer_variants import GBufferVariants
from .model_anchor import ModelAnchors
from .motion import MotionVectors
from .scene_lod import SceneLod

GL_SRGB8_ALPHA8 = 0x8C43


#: Width of the morph-delta texture (texels); its height follows the data.
MORPH_TEXTURE_WIDTH = 4096
#: Joint rows (vec4) a uniform block holds: GL's guaranteed 16 KiB block (341 joints); a larger
#: skin reads its joints from a texture instead
MAX_UNIFORM_JOINT_ROWS = 16384 // 16


class GPUItem:
    def __init__(self, item: DrawItem, vao: moderngl.VertexArray, program: moderngl.Program,
                 texture: moderngl.Texture | None, defines: dict, content: list) -> None:
        self.item = item
        self.vao = vao
        self.program = program
        self.texture = texture
        self.defines = defines
        self.content = content          # (buffer, format, attribute) of the vertex array
        # the joint rows: a uniform buffer (3 (J + 1) vec4) or a 3 x (J + 1) RGBA32F texture
        self.joints: moderngl.Buffer | moderngl.Texture | None = None
        self.morph_deltas: moderngl.Texture | None = None
        self.morph_weights: moderngl.Texture | None = None  # T x 1 R32F
        # a deforming item: its deform pass (``passes.deform``) poses its vertices into
        # ``posed`` (position, normal: n x 3 float32 each, object space) once per pose, and
        # ``vao`` reads them
        self.deformer = None
        self.posed: tuple[moderngl.Buffer, moderngl.Buffer] | None = None
        self.stale = False              # posed since the buffers were last written


class SceneGPU:
    """Uploads ``scene`` to ``gpu``; draws it into the bound G-buffer."""

    def __init__(self, gpu: GPU, scene: Scene) -> None:
        self.gpu = gpu
        self.scene = scene
        self.res = gpu.resources("scene")
        self.center, self.radius = scene.center_radius()
        self.rest_center = self.center          # the loaded scene's: the model anchor's origin
        self.bounds = scene.bounds()
        #: the items are posed (``pose`` with a clip), not at rest: 'surface' reads the model
        #: anchor (``passes.model_anchor``) instead of the world position
        self.posed = False
        self.anchors = None        # ModelAnchors, made when a posed frame first asks for them
        self.motion = None         # MotionVectors, made when a frame first asks for them
        self.variants = None       # GBufferVariants: the programs that write those
        self.items: list[GPUItem] = []
        self.lod = None            # SceneLod, made when a frame first asks for levels
        self.last_triangles = 0    # triangles the last draw submitted
        # instances share their arrays (and their material's texture): each is uploaded once
        # (20,000 instances of a textured box uploaded 20,000 textures: past a minute on
        # llvmpipe, found by the render fuzz harness)
        self._buffers: dict = {}
        self._textures: dict = {}
        self._stale = False        # some item's posed buffers are stale (``deform``)
        try:
            for item in scene.items:
                self.items.append(self._upload(item))
        except Exception:
            self.res.release()
            raise

    def _upload(self, item: DrawItem) -> GPUItem:
        tex = None
        if item.material.texture is not None and item.uvs is not None:
            tex = self._textures.get(id(item.material.texture))
        if tex is None and item.material.texture is not None and item.uvs is not None:
            img = np.ascontiguousarray(item.material.texture[::-1])  # v = 0 is the bottom row
            h, w = img.shape[:2]
            tex = self.res.texture((w, h), 4, "f1", data=img.tobytes(),
                                   internal_format=GL_SRGB8_ALPHA8)
            tex.build_mipmaps()
            tex.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
            tex.repeat_x = tex.repeat_y = True
            self._textures[id(item.material.texture)] = tex
            # no anisotropic filtering: the chain samples a texture once per pixel (or block)
            # and pixelates it; on llvmpipe 4x anisotropy cost 3.7 of 17 ms of the G-buffer
        defines = {"HAS_UV": item.uvs is not None and tex is not None,
                   "HAS_COLOR": item.colors is not None,
                   "HAS_TEXTURE": tex is not None}
        prog = self.gpu.shaders.program("gbuffer.vert", "gbuffer.frag", defines, pin=True)
        rest = [(self._buffer(item.positions, np.float32), "3f", "in_position"),
                (self._buffer(item.normals, np.float32), "3f", "in_normal")]
        posed = None
        if item.deforms:
            n = int(item.positions.shape[0])
            posed = tuple(self.res.buffer(reserve=max(n, 1) * 12) for _ in range(2))
            content = [(posed[0], "3f", "in_position"), (posed[1], "3f", "in_normal")]
        else:
            content = list(rest)
        if defines["HAS_UV"]:
            content.append((self._buffer(item.uvs, np.float32), "2f", "in_uv"))
        if defines["HAS_COLOR"]:
            content.append((self._buffer(item.colors, np.float32), "4f", "in_color"))
        ibo = self._buffer(item.indices, np.uint32)
        vao = self.res.vertex_array(prog, content, index_buffer=ibo)
        g = GPUItem(item, vao, prog, tex, defines, content)
        rows = 0
        if item.skin is not None:
            rows = max(int(item.skin.joints.max()) + 1, 1 if item.joint_matrices is None
                       else len(item.joint_matrices))
            if 3 * rows <= MAX_UNIFORM_JOINT_ROWS:
                g.joints = self.res.buffer(reserve=3 * rows * 16)
            else:
                g.joints = self.res.texture((3, rows), 4, "f4")
        if posed is not None:
            self._deformer(g, rest, posed)
            self._stale = True
        if item.morph is not None:
            g.morph_deltas = self._morph_texture(item)
            g.morph_weights = self.res.texture((item.morph.count, 1), 1, "f4")
        self._write_pose(g)
        return g

    def _deformer(self, g: GPUItem, rest: list, posed) -> None:
        """The deform pass that poses ``g``'s vertices (``rest``: its rest-pose position and
        normal buffers) into ``posed`` (``passes.deform``: compute on GL 4.3, transform
        feedback on 3.3): made once per item, run per pose."""
        g.deformer = deformer(self.gpu, self.res, g, (rest[0][0], rest[1][0]), posed)
        g.posed = posed
        g.stale = True

    def deform(self) -> None:
        """Pose every deforming item posed since its buffers were last written. The G-buffer
        pass calls this before it clears: the compute path's memory barrier makes llvmpipe
        finish what is queued, and a clear finished on its own is a pass over the whole
        G-buffer's memory (binned with the draws that follow it, llvmpipe clears each tile in
        cache); measured on the 60k-vertex tube, 1 to 3 ms a frame."""
        if not self._stale:
            return
        stale = [g for g in self.items if g.stale]
        if any(not g.deformer.compute for g in stale):
            self.gpu.scratch_framebuffer().use()     # transform feedback needs a framebuffer
        for g in stale:
            self._deform(g)
        self._stale = False

    def _deform(self, g: GPUItem) -> None:
        """Pose ``g``'s vertices into its posed buffers (no readback). A complete framebuffer
        must be bound for the transform feedback path (the G-buffer's in ``draw``, the scratch
        one in ``capture``)."""
        g.deformer.run()
        g.stale = False

    def _buffer(self, array, dtype) -> moderngl.Buffer:
        """The buffer of ``array`` (uploaded on first use: instances share their arrays; the
        scene's items keep the arrays alive, so their ids stay unique)."""
        key = (id(array), np.dtype(dtype).str)
        buf = self._buffers.get(key)
        if buf is None:
            buf = self._buffers[key] = self.res.buffer(np.ascontiguousarray(array, dtype))
        return buf

    def _morph_texture(self, item: DrawItem) -> moderngl.Texture:
        m = item.morph
        parts = [m.positions] if m.normals is None else [m.positions, m.normals]
        texels = np.stack(parts, axis=2).reshape(-1, 3)          # (target, vertex, kind)
        w = MORPH_TEXTURE_WIDTH
        h = -(-len(texels) // w)
        data = np.zeros((h * w, 4), np.float32)
        data[:len(texels), :3] = texels
        return self.res.texture((w, h), 4, "f4", data=data.tobytes())

    def _write_pose(self, g: GPUItem) -> None:
        """Joint matrices and morph weights of ``g.item`` to their textures (no vertex data).
        The joint store is not written where the deform pass does not read it (the shared
        blends compose their rows from the matrices on the CPU). It is still made at upload:
        its kind and size set the pass's variant and the rows the blends are padded to."""
        it = g.item
        reads = g.deformer is None or g.deformer.reads_joints
        if g.joints is not None and it.joint_matrices is not None and reads:
            m = np.asarray(it.joint_matrices, np.float64)
            rows = g.joints.size[1] if isinstance(g.joints, moderngl.Texture) else \
                g.joints.size // 48
            data = np.zeros((rows, 3, 4), np.float32)
            n = min(rows, len(m))
            data[:n] = m[:n, :3, :]                  # texel r of texture row j = matrix row r
            g.joints.write(np.nan_to_num(data).tobytes())
        if g.morph_weights is not None:
            w = it.morph_weights if it.morph_weights is not None else it.morph.weights
            g.morph_weights.write(np.nan_to_num(np.asarray(w, np.float32)).tobytes())

    def frame(self, bounds: np.ndarray) -> None:
        """Frame ``bounds`` (2 x 3 world AABB) instead of the loaded scene's."""
        self.bounds = np.asarray(bounds, np.float64)
        self.center, self.radius = bounding_sphere(self.bounds)

    def pose(self, items, rest: bool = False) -> None:
        """New transforms for the uploaded items (``scene.animation.pose``): same order, same
        vertex data; nothing is uploaded again. ``rest``: the items are the rest pose."""
        self.posed = not rest
        with self.gpu.activate():         # texture writes go to this GPU's context
            for g, it in zip(self.items, items):
                g.item = it
                if it.deforms:
                    self._write_pose(g)
                    g.stale = True      # posed again at its next draw (or capture)
                    self._stale = True

    @property
    def triangle_count(self) -> int:
        return self.scene.triangle_count

    def index_buffer(self, item: DrawItem) -> moderngl.Buffer:
        """The index buffer of ``item`` (uploaded with the item)."""
        return self._buffer(item.indices, np.uint32)

    def model_anchors(self):
        """The items' model anchors (``passes.model_anchor``), made on first use."""
        if self.anchors is None:
            self.anchors = ModelAnchors(self)
        return self.anchors

    def motion_vectors(self):
        """The items' previous-pose inputs (``passes.motion``), made on first use."""
        if self.motion is None:
            self.motion = MotionVectors(self)
        return self.motion

    def levels(self):
        """The scene's levels of detail (``passes.scene_lod``), built off this thread."""
        if self.lod is None:
            self.lod = SceneLod(self)
        return self.lod

    def draw(self, camera, proj: np.ndarray, lod=None, anchors=None, motion=None,
             texels=None) -> None:
        """Draw every item with ``proj`` (the raster projection) into the bound framebuffer;
        ``lod`` (a ``LodView``) picks each item's level of detail; ``anchors`` (the
        ``ModelAnchors``), ``motion`` (the prepared ``MotionVectors``): the programs that also
        write the model anchor, the motion vectors (``passes.gbuffer_variants``; full
        meshes); ``texels``: with ``anchors``, the surface texels' uniforms."""
        if (anchors is not None or motion is not None) and self.variants is None:
            self.variants = GBufferVariants(self)
        ctx = self.gpu.ctx
        proj32 = tuple(float32(proj.T).ravel())
        self.last_triangles = 0
        for i, g in enumerate(self.items):
            it = g.item
            mv = camera.model_view(it.transform)
            nm = np.linalg.inv(mv[:3, :3]).T
            if not (np.all(np.isfinite(nm)) and np.all(np.isfinite(mv))):
                continue  # a degenerate (scale 0) transform draws nothing
            p, extra_vao = (g.program, None) if anchors is None and motion is None else \
                self.variants.program(i, g, anchors, motion, texels)
            p["u_model_view"].value = tuple(float32(mv.T).ravel())
            p["u_normal_matrix"].value = tuple(float32(nm.T).ravel())
            p["u_proj"].value = proj32
            p["u_base_color"].value = tuple(float(c) for c in it.material.base_color)
            p["u_object_id"].value = float(it.object_id)
            p["u_alpha_cutoff"].value = (float(it.material.alpha_cutoff)
                                         if it.material.alpha_mode == "MASK" else -1.0)
            if g.texture is not None:
                g.texture.use(0)
                p["u_texture"].value = 0
            if g.stale:
                self._deform(g)
            # the raster projection flips y, which flips the winding: CCW faces arrive as CW
            ctx.front_face = "ccw" if it.mirrored else "cw"
            if it.material.double_sided:
                ctx.disable(moderngl.CULL_FACE)
            else:
                ctx.enable(moderngl.CULL_FACE)
                ctx.cull_face = "back"
            if extra_vao is not None:
                vao, tris = extra_vao, it.triangle_count
            else:
                vao, tris = (g.vao, it.triangle_count) if lod is None else \
                    lod.pick(i, g, camera)
            vao.render(moderngl.TRIANGLES)
            self.last_triangles += tris
        ctx.disable(moderngl.CULL_FACE)
        ctx.front_face = "ccw"

    def capture(self, index: int, model_view: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The posed vertices of item ``index`` as the G-buffer's vertex stage computes them,
        read back by transform feedback: ``(positions n x 3, normals n x 3)`` in the frame of
        ``model_view`` (4 x 4 float64 applied after the item's transform; normals through its
        inverse transpose, not normalised). For tests and the reference comparison."""
        g = self.items[index]
        ctx = self.gpu.ctx
        mv = model_view @ g.item.transform
        nm = np.linalg.inv(mv[:3, :3]).T
        defines = dict(g.defines, CAPTURE=True)
        src = assemble("gbuffer.vert", self.gpu.glsl_version, defines)
        n = int(g.item.positions.shape[0])
        made = []          # released in reverse, also when something here raises
        with self.gpu.activate():
            try:
                prog = ctx.program(vertex_shader=src, varyings=["v_view_position", "v_normal"])
                made.append(prog)
                out = ctx.buffer(reserve=n * 6 * 4)
                made.append(out)
                self.gpu.scratch_framebuffer().use()
                if g.stale:
                    self._deform(g)
                content = [c for c in g.content if c[2] in prog]
                vao = ctx.vertex_array(prog, content)
                made.append(vao)
                prog["u_model_view"].value = tuple(mv.T.astype(np.float32).ravel())
                prog["u_normal_matrix"].value = tuple(nm.T.astype(np.float32).ravel())
                if "u_proj" in prog:
                    prog["u_proj"].value = tuple(np.eye(4, dtype=np.float32).ravel())
                vao.transform(out, moderngl.POINTS, vertices=n)
                data = np.frombuffer(out.read(), np.float32).reshape(n, 6).astype(np.float64)
            finally:
                for obj in reversed(made):
                    obj.release()
        return data[:, :3], data[:, 3:]

    def release(self) -> None:
        for part in (self.variants, self.anchors, self.motion):
            if part is not None:
                part.release()
        self.variants = self.anchors = self.motion = None
        if self.lod is not None:
            self.lod.release()
            self.lod = None
        self.res.release()
        self._buffers.clear()
        self._textures.clear()
        self.items.clear()
