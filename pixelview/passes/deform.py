"""The deform pass (docs/animation.md, "On the GPU"): a deforming item's vertices posed once per
pose (morph deltas, linear blend skinning) into the posed position and normal buffers that the
item's static G-buffer program draws.

Two implementations of the same equations (``shaders/common/deform.glsl``): on GL 4.3 a compute
shader (``deform.comp``) over shader storage buffers, on the GL 3.3 path transform feedback of
a vertex-only program (``deform.vert``, rasterizer discard). llvmpipe runs a compute dispatch
on all its cores but the vertex stage of a transform feedback draw on one: the 60,000-vertex
tube of the benchmark poses in about half the time by compute."""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu.context import GPU, Resources

#: vertices per compute work group (llvmpipe: 128 to 512 alike, 1024 slower)
GROUP = 256
#: work groups per dispatch (GL guarantees 65535 in x); a larger item takes several
MAX_GROUPS = 65535
#: a skinned item is blended once per distinct (joints, weights) row (``SharedBlends``) when
#: it has at most 1 / SHARED_RATIO as many such rows as vertices, and at most MAX_SHARED of them
SHARED_RATIO = 2
MAX_SHARED = 16384


class Deformer:
    """Poses one item (``g``, a ``scene_gpu.GPUItem`` with its joint store and morph textures
    made) from its rest-pose buffers ``rest`` (position, normal: n x 3 float32) into
    ``posed`` (two buffers of the same shape). Made once at upload, ``run()`` once per pose."""

    #: whether the pass reads the item's joint store (``g.joints``); not where the blends
    #: are shared, so the per-pose upload to it is skipped there (``SceneGPU._write_pose``)
    reads_joints = True

    def __init__(self, gpu: GPU, res: Resources, g, rest: tuple, posed: tuple) -> None:
        self.gpu = gpu
        self.g = g
        self.rest = rest
        self.posed = posed
        self.vertices = int(g.item.positions.shape[0])
        skin = g.item.skin
        # per set of four influences: (joints n x 4 uint16, weights n x 4 float32)
        self.sets: list[tuple[moderngl.Buffer, moderngl.Buffer]] = []
        if skin is not None:
            j, w = skin.joints, skin.weights
            for k in range(skin.influences // 4):
                self.sets.append((
                    res.buffer(np.ascontiguousarray(j[:, 4 * k:4 * k + 4], np.uint16)),
                    res.buffer(np.ascontiguousarray(w[:, 4 * k:4 * k + 4], np.float32))))
        self.defines = {}
        if skin is not None:
            self.defines["HAS_SKIN"] = True
            self.defines["SKIN_8"] = skin.influences > 4
            if isinstance(g.joints, moderngl.Buffer):
                self.defines["JOINT_ROWS"] = g.joints.size // 16
        if g.item.morph is not None:
            self.defines["HAS_MORPH"] = True
            self.defines["MORPH_STRIDE"] = 1 if g.item.morph.normals is None else 2

    def _bind(self, prog) -> None:
        """The joint store and the morph textures of the item, for ``prog``."""
        g = self.g
        if isinstance(g.joints, moderngl.Buffer):
            if "Joints" in prog:           # not read where the blends are shared
                prog["Joints"].binding = 1
                g.joints.bind_to_uniform_block(1)
        elif g.joints is not None and "u_joints" in prog:
            g.joints.use(1)
            prog["u_joints"].value = 1
        if g.morph_deltas is not None:
            g.morph_deltas.use(2)
            g.morph_weights.use(3)
            prog["u_morph_deltas"].value = 2
            prog["u_morph_weights"].value = 3
            prog["u_morph_count"].value = g.item.morph.count
            prog["u_morph_vertices"].value = self.vertices

    def run(self) -> None:
        raise NotImplementedError


class FeedbackDeformer(Deformer):
    """The GL 3.3 path: transform feedback of ``deform.vert`` into the posed buffers."""

    compute = False

    def __init__(self, gpu: GPU, res: Resources, g, rest: tuple, posed: tuple) -> None:
        super().__init__(gpu, res, g, rest, posed)
        self.program = gpu.shaders.feedback("deform.vert", ("v_position", "v_normal"),
                                            self.defines, pin=True)
        content = [(rest[0], "3f", "in_position"), (rest[1], "3f", "in_normal")]
        for k, (jb, wb) in enumerate(self.sets):
            content += [(jb, "4u2", f"in_joints{k}"), (wb, "4f", f"in_weights{k}")]
        content = [c for c in content if c[2] in self.program]
        self.vao = res.vertex_array(self.program, content)

    def run(self) -> None:
        """A complete framebuffer must be bound (the G-buffer's in ``draw``, the scratch one in
        ``capture``): with the standalone context's empty default one the draw is
        GL_INVALID_FRAMEBUFFER_OPERATION and writes nothing. moderngl's ``transform`` enables
        rasterizer discard around the draw; nothing is read back."""
        self._bind(self.program)
        if self.vertices:
            self.vao.transform(list(self.posed), moderngl.POINTS, vertices=self.vertices)


class SharedBlends:
    """Eq. A2's blended matrix B = sum_k w_k M_j(k) once per distinct (joints, weights) row of a
    skinned item instead of once per vertex: a character's vertices share few such rows (the
    lumberjack 432 of 3,068, the benchmark's tube 600 of 60,000), so the deform pass reads 3
    rows of B per vertex where it would fetch and weigh 3 per influence (12 for 4), the loads
    that are about half of its time on llvmpipe. B is composed per pose on the CPU in float64
    (C x K x 12 multiply-adds, C the distinct rows) and written as float32, so it is the same
    sum as the per-vertex blend to float32 rounding (tests/test_deform_pass.py)."""

    def __init__(self, res: Resources, joints: np.ndarray, weights: np.ndarray,
                 index: np.ndarray) -> None:
        self.joints = joints              # C x K int64
        self.weights = weights            # C x K float64
        self.index = res.buffer(np.ascontiguousarray(index, np.uint32))
        self.rows = res.buffer(reserve=max(len(joints), 1) * 48)   # C x 3 vec4 (std430)

    @classmethod
    def build(cls, res: Resources, skin, vertices: int) -> "SharedBlends | None":
        """The shared blends of ``skin``, or None where its rows are not shared enough."""
        k = skin.influences
        key = np.concatenate([skin.joints.astype(np.float64),
                              skin.weights.astype(np.float32).astype(np.float64)], axis=1)
        rows, index = np.unique(key, axis=0, return_inverse=True)
        if len(rows) * SHARED_RATIO > vertices or len(rows) > MAX_SHARED:
            return None
        return cls(res, rows[:, :k].astype(np.int64), rows[:, k:], index.ravel())

    def write(self, joint_matrices, joint_rows: int) -> None:
        """B of every shared row for this pose (``joint_rows``: the rows of the joint store;
        a joint beyond the matrices reads zeros there, and here)."""
        m = np.zeros((max(joint_rows, int(self.joints.max()) + 1), 3, 4))
        if joint_matrices is not None:
            jm = np.nan_to_num(np.asarray(joint_matrices, np.float64)[:, :3, :])
            m[:min(len(jm), len(m))] = jm[:len(m)]
        b = np.einsum("ck,ckij->cij", self.weights, m[self.joints])
        self.rows.write(np.ascontiguousarray(b, np.float32).tobytes())


class ComputeDeformer(Deformer):
    """The GL 4.3 path: ``deform.comp`` over the rest and posed buffers as shader storage
    (with ``SharedBlends`` where the item's influence rows are shared)."""

    compute = True

    def __init__(self, gpu: GPU, res: Resources, g, rest: tuple, posed: tuple) -> None:
        super().__init__(gpu, res, g, rest, posed)
        skin = g.item.skin
        self.blends = None if skin is None else SharedBlends.build(res, skin, self.vertices)
        defines = dict(self.defines, DEFORM_GROUP=GROUP)
        if self.blends is not None:
            defines["SHARED_BLENDS"] = True
            self.reads_joints = False      # the rows of B are composed from the matrices
        self.program = gpu.shaders.compute("deform.comp", defines, pin=True)

    def _joint_rows(self) -> int:
        j = self.g.joints
        if j is None:
            return 0
        return j.size // 48 if isinstance(j, moderngl.Buffer) else j.size[1]

    def run(self) -> None:
        if not self.vertices:
            return
        p = self.program
        self._bind(p)
        self.rest[0].bind_to_storage_buffer(0)
        self.rest[1].bind_to_storage_buffer(1)
        if self.blends is not None:
            self.blends.write(self.g.item.joint_matrices, self._joint_rows())
            self.blends.index.bind_to_storage_buffer(2)
            self.blends.rows.bind_to_storage_buffer(3)
        else:
            for k, (jb, wb) in enumerate(self.sets):
                jb.bind_to_storage_buffer(2 + 2 * k)
                wb.bind_to_storage_buffer(3 + 2 * k)
        self.posed[0].bind_to_storage_buffer(6)
        self.posed[1].bind_to_storage_buffer(7)
        p["u_vertices"].value = self.vertices
        groups = -(-self.vertices // GROUP)
        for first in range(0, groups, MAX_GROUPS):
            p["u_first"].value = first * GROUP
            p.run(min(MAX_GROUPS, groups - first))
        # the posed buffers are read next as vertex attributes (the G-buffer draw, a capture)
        self.gpu.ctx.memory_barrier(moderngl.VERTEX_ATTRIB_ARRAY_BARRIER_BIT)


def deformer(gpu: GPU, res: Resources, g, rest: tuple, posed: tuple) -> Deformer:
    """The deform pass of item ``g`` for this GPU: compute on GL 4.3, transform feedback on the
    GL 3.3 path."""
    cls = ComputeDeformer if gpu.compute else FeedbackDeformer
    return cls(gpu, res, g, rest, posed)
