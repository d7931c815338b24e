"""The model anchor of ``dither.anchor`` 'surface' on a posed scene (docs/algorithm.md, "Dither
anchors"): the G-buffer also writes each pixel's surface point in the scene's rest pose, so the
dither cells ride on the body as it animates instead of the world (a turning wheel carries its
pattern, a swinging arm its own).

What the G-buffer's vertex stage reads as the anchor, per item, relative to the scene's rest
centre (float64 on the CPU, cast to float32 once):

- a rigid item (also a static one): its rest buffers through its transform in the loaded scene
  (the rest pose; one matrix ``A``), so a rigid animated node keeps its node-local position;
- a morphed item: the same, on the vertices without their deltas (so a NaN delta can never reach
  the anchor);
- a skinned item: its vertices and normals skinned once with the rest pose's joint matrices
  (eq. A2, normals by the cofactor, eq. A3), uploaded as two buffers beside the rest ones
  (``A`` = identity): the rest pose need not be the bind pose moved as a whole (the shared
  Blender cylinder's is bent).

An item without a finite ``A`` (a degenerate transform, non-finite morph deltas: one warning)
writes no anchor: its blocks keep the screen anchor's entry.
"""

from __future__ import annotations

import warnings

import moderngl
import numpy as np

from ..gpu.context import float32
from ..gpu.shaders import assemble


class AnchorWarning(UserWarning):
    """An item whose blocks fall back to the screen dither anchor."""


def anchor_matrix(item, centre) -> np.ndarray | None:
    """``A`` for ``item`` of the loaded (rest-pose) scene, relative to ``centre`` (the identity
    for a skinned item, whose anchor buffers are in that frame already); None where it has no
    finite one."""
    if item.morph is not None and not np.isfinite(item.morph.positions).all():
        return None
    if item.skin is not None and item.joint_matrices is not None:
        return np.eye(4)
    shift = np.eye(4)
    shift[:3, 3] = -np.asarray(centre, np.float64)
    a = shift @ np.asarray(item.transform, np.float64)
    if not np.isfinite(a).all() or abs(np.linalg.det(a[:3, :3])) < 1e-300:
        return None
    return a


def skinned_rest(item, centre) -> tuple[np.ndarray, np.ndarray] | None:
    """A skinned item's vertices (relative to ``centre``) and normals in the rest pose, n x 3
    float64 each; None where they are not finite."""
    m = np.asarray(item.joint_matrices, np.float64)[:, :3, :]
    blend = np.einsum("nk,nkij->nij", item.skin.weights.astype(np.float64),
                      m[item.skin.joints.astype(np.int64)])
    t = np.asarray(item.transform, np.float64)
    lin = np.einsum("ab,nbc->nac", t[:3, :3], blend[:, :, :3])           # world linear part
    off = blend[:, :, 3] @ t[:3, :3].T + t[:3, 3] - np.asarray(centre, np.float64)
    p = np.einsum("nij,nj->ni", lin, item.positions.astype(np.float64)) + off
    a0, a1, a2 = lin[:, 0], lin[:, 1], lin[:, 2]
    cof = np.stack([np.cross(a1, a2), np.cross(a2, a0), np.cross(a0, a1)], axis=1)
    n = np.einsum("nij,nj->ni", cof, item.normals.astype(np.float64))
    if not (np.isfinite(p).all() and np.isfinite(n).all()):
        return None
    return p, n


def _content(g, prog, rest) -> list:
    """The anchor attributes of item ``g`` (with its G-buffer ones where ``prog`` is given,
    those ``prog`` reads): the anchor buffers ``rest`` (None: the item's rest buffers; a rigid
    item's are its own)."""
    if rest is None:
        rest = g.deformer.rest if g.deformer is not None else (g.content[0][0],
                                                                 g.content[1][0])
    anchor = [(rest[0], "3f", "in_anchor_position"), (rest[1], "3f", "in_anchor_normal")]
    if prog is None:
        return anchor
    return [c for c in list(g.content) + anchor if c[2] in prog]


class ModelAnchors:
    """The anchor matrices and buffers of a ``SceneGPU``'s items (the programs that read them:
    ``passes.gbuffer_variants``); released with the scene."""

    def __init__(self, scene_gpu) -> None:
        self.sg = scene_gpu
        self.res = scene_gpu.gpu.resources("model anchors")
        self.matrices = []
        self.buffers = []                         # a skinned item's rest-pose anchor buffers
        for it in scene_gpu.scene.items:          # the loaded scene: the rest pose
            a = anchor_matrix(it, scene_gpu.rest_center)
            bufs = None
            if a is not None and it.skin is not None and it.joint_matrices is not None:
                rest = skinned_rest(it, scene_gpu.rest_center)
                if rest is None:
                    a = None
                else:
                    bufs = tuple(self.res.buffer(np.ascontiguousarray(v, np.float32))
                                 for v in rest)
            self.buffers.append(bufs)
            if a is None and it.morph is not None and \
                    not np.isfinite(it.morph.positions).all():
                warnings.warn(f"'{it.name}': morph target deltas are not finite: its blocks "
                              "keep the screen dither anchor", AnchorWarning, stacklevel=2)
            self.matrices.append(a)

    def attributes(self, index: int, g) -> list:
        """The anchor attributes of item ``index`` (``g``) for its vertex array."""
        return _content(g, None, self.buffers[index])

    def set_uniforms(self, index: int, prog) -> None:
        a = self.matrices[index]
        valid = a is not None
        if not valid:
            a = np.eye(4)
        nm = np.linalg.inv(a[:3, :3]).T
        prog["u_anchor_matrix"].value = tuple(float32(a.T).ravel())
        if "u_anchor_normal_matrix" in prog:
            prog["u_anchor_normal_matrix"].value = tuple(float32(nm.T).ravel())
        prog["u_anchor_valid"].value = valid

    def capture(self, index: int) -> np.ndarray:
        """Item ``index``'s per-vertex model anchor as the G-buffer's vertex stage computes it
        (n x 3, read back by transform feedback; tests and the reference comparison)."""
        g = self.sg.items[index]
        ctx = self.sg.gpu.ctx
        src = assemble("gbuffer.vert", self.sg.gpu.glsl_version,
                       dict(g.defines, CAPTURE=True, ANCHOR_OUT=True))
        n = int(g.item.positions.shape[0])
        made = []
        with self.sg.gpu.activate():
            try:
                prog = ctx.program(vertex_shader=src, varyings=["v_anchor"])
                made.append(prog)
                out = ctx.buffer(reserve=max(n, 1) * 12)
                made.append(out)
                self.sg.gpu.scratch_framebuffer().use()
                vao = ctx.vertex_array(prog, _content(g, prog, self.buffers[index]))
                made.append(vao)
                a = self.matrices[index] if self.matrices[index] is not None else np.eye(4)
                prog["u_anchor_matrix"].value = tuple(float32(a.T).ravel())
                vao.transform(out, moderngl.POINTS, vertices=n)
                data = np.frombuffer(out.read(), np.float32).reshape(-1, 3)[:n]
            finally:
                for obj in reversed(made):
                    obj.release()
        return data.astype(np.float64)

    def release(self) -> None:
        self.res.release()
