"""The G-buffer programs that write more than its three targets (stage 0): the model anchor
(``passes/model_anchor.py``, ``ANCHOR_OUT``, attachment 3) and the motion vectors
(``passes/motion.py``, ``MOTION_OUT``, the next attachment), with the anchor the surface texels
(``pixelate.grid`` 'surface', ``TEXEL_SNAP``: the attributes at the texel centres), one
program and vertex array per (item, variant), made on first use and released with the scene.
Such a frame draws the full meshes (no level of detail)."""

from __future__ import annotations

import moderngl


class GBufferVariants:
    def __init__(self, scene_gpu) -> None:
        self.sg = scene_gpu
        self.res = scene_gpu.gpu.resources("gbuffer variants")
        self._made: dict = {}

    def program(self, index: int, g, anchors=None, motion=None, texels=None) \
            -> tuple[moderngl.Program, moderngl.VertexArray]:
        """Item ``index``'s (``g``) program and vertex array writing the anchor (``anchors``: a
        ``ModelAnchors``) and / or the motion (``motion``: a prepared ``MotionVectors``), their
        uniforms set; ``texels``: the surface texels' uniforms (``texel_uniforms``; with
        ``anchors``)."""
        key = (index, anchors is not None, motion is not None, texels is not None)
        made = self._made.get(key)
        if made is None:
            defines = dict(g.defines)
            extra = []
            if anchors is not None:
                defines["ANCHOR_OUT"] = True
                extra += anchors.attributes(index, g)
                defines["TEXEL_SNAP"] = texels is not None
                defines["TEXEL_LOCATION"] = 5 if motion is not None else 4
                defines["TEXEL_NORMAL_LOCATION"] = defines["TEXEL_LOCATION"] + 1
            if motion is not None:
                defines["MOTION_OUT"] = True
                defines["MOTION_LOCATION"] = 4 if anchors is not None else 3
                extra += motion.attributes(index, g)
            prog = self.sg.gpu.shaders.program("gbuffer.vert", "gbuffer.frag", defines,
                                               pin=True)
            content = [c for c in list(g.content) + extra if c[2] in prog]
            vao = self.res.vertex_array(prog, content,
                                        index_buffer=self.sg.index_buffer(g.item))
            made = self._made[key] = (prog, vao)
        prog, vao = made
        if anchors is not None:
            anchors.set_uniforms(index, prog)
        if motion is not None:
            motion.set_uniforms(index, prog)
        for name, value in (texels or {}).items():
            prog[name].value = value
        return prog, vao

    def release(self) -> None:
        self.res.release()
        self._made.clear()
