"""Stage 6: hysteresis (docs/algorithm.md). Exact on GL 4.3 (union-find over the candidate
list the NMS pass appends to, compute shaders), or 3x3 growth passes (the GL 3.3 path and the
``edge.hysteresis_passes`` speed knob)."""

from __future__ import annotations

import moderngl
import numpy as np

from .base import Pass, Target, depth_test, mrt_framebuffer


class CandidateList:
    """The buffers of the compute path's exact hysteresis: the candidate list the NMS pass
    appends to, pixel -> slot, union-find labels and strong-root flags (docs/algorithm.md,
    stage 6). Sized for the worst case (every pixel a candidate)."""

    def __init__(self, res) -> None:
        self.res = res
        self.counts = res.buffer(reserve=32)
        self.cand = self.slot = self.labels = self.strong = None
        self._n = 0
        self.used = -1

    def free(self) -> None:
        """Release the per-pixel buffers (a frame that did not use them: see ``sweep``)."""
        for b in (self.cand, self.slot, self.labels, self.strong):
            if b is not None:
                self.res.release(b)
        self.cand = self.slot = self.labels = self.strong = None
        self._n = 0

    def reset(self, size) -> None:
        self.used = self.res.gpu.frame_index
        n = int(size[0]) * int(size[1])
        if n != self._n:
            for b in (self.cand, self.slot, self.labels, self.strong):
                if b is not None:
                    self.res.release(b)
            self.cand, self.slot, self.labels, self.strong = (
                self.res.buffer(reserve=4 * n) for _ in range(4))
            self._n = n
        # zero clears only: a clear with a chunk pattern is built on the CPU by moderngl (11 ms
        # for 1280x720 where a zero clear takes 0.13 ms), so slot[] stores list index + 1
        self.counts.clear()
        self.slot.clear()
        self.strong.clear()
        self.bind()

    def bind(self) -> None:
        for i, b in enumerate((self.counts, self.cand, self.slot, self.labels, self.strong)):
            b.bind_to_storage_buffer(i)

    def read_counts(self) -> tuple[int, int]:
        c = np.frombuffer(self.counts.read(8), np.uint32)
        return int(c[0]), int(c[1])


class HysteresisPass(Pass):
    """Stage 6. Exact by default: on GL 4.3, union-find over the candidate list (compute), whose
    last pass also scatters the sub-pixel offsets and the outline blocks of the edge pixels; on
    GL 3.3, 3x3 growth passes until an occlusion query counts no change.
    ``hysteresis_passes = n > 0`` runs exactly n growth passes instead (a speed knob)."""

    name = "hysteresis"
    CHECK_EVERY = 8  # growth passes between two occlusion-query checks (GL 3.3 exact path)
    GL_R8, GL_RG32F = 0x8229, 0x8230

    def __init__(self, gpu) -> None:
        super().__init__(gpu)
        self.ping = Target(self.res, 1, "f1")
        self.pong = Target(self.res, 1, "f1")
        self.subpixel = Target(self.res, 2, "f4")
        self.outline_blocks = Target(self.res, 1, "f1")   # block grid: the scattered outline
        self.candidates = CandidateList(self.res) if gpu.compute else None
        self.query = self.res.query(samples=True)
        self.last_passes = 0  # growth passes of the last exact GL 3.3 run
        self._masked_fbos: dict = {}

    def sweep(self, frame_index: int) -> None:
        if self.candidates is not None and self.candidates.used < frame_index:
            self.candidates.free()

    def render_list(self, grad, magnitude, refine: bool, outline=None, P: int = 1,
                    write_subpixel: bool = False, tile=(0, 0)):
        """The compute path, after ``NMSPass.render(..., candidates)``. ``refine``: the eq. 8
        fit (else offsets 0); ``outline`` (a block-grid R8 target) receives the outline blocks
        for PixelSize ``P``; ``tile``: the tile of an atlas page (``Frame.tile``). Returns
        (edges, subpixel)."""
        size = grad.size
        w, h = size
        edges = self.ping.ensure(size)
        self.ping.fbo.clear(0.0, 0.0, 0.0, 0.0)
        cl = self.candidates
        cl.bind()
        ctx = self.gpu.ctx
        ctx.memory_barrier()
        args = self.gpu.shaders.compute("hysteresis_args.comp")
        args["u_which"].value = 0
        args.run(1)
        ctx.memory_barrier()
        merge = self.gpu.shaders.compute("hysteresis_merge.comp")
        merge["u_size"].value = size
        merge.run_indirect(cl.counts, 8)
        ctx.memory_barrier()
        self.gpu.shaders.compute("hysteresis_resolve.comp").run_indirect(cl.counts, 8)
        ctx.memory_barrier()
        defines = {"OUTLINE": outline is not None, "WRITE_SUBPIXEL": write_subpixel,
                   "NO_SUBPIXEL": not refine}
        out = self.gpu.shaders.compute("hysteresis_output.comp", defines)
        edges.bind_to_image(0, read=False, write=True, format=self.GL_R8)
        if outline is not None:
            outline.fbo.clear(0.0, 0.0, 0.0, 0.0)
            outline.texture.bind_to_image(1, read=False, write=True, format=self.GL_R8)
            out["u_P"].value = P
            out["u_blocks"].value = outline.texture.size
            out["u_tile"].value = tuple(int(v) for v in tile)
        sub = None
        if write_subpixel:
            sub = self.subpixel.ensure(size)
            self.subpixel.fbo.clear(0.0, 0.0, 0.0, 0.0)
            sub.bind_to_image(2, read=False, write=True, format=self.GL_RG32F)
        grad.use(0)
        magnitude.use(1)
        for name, unit in (("u_grad", 0), ("u_magnitude", 1)):
            if name in out:
                out[name].value = unit
        out["u_size"].value = size
        out.run_indirect(cl.counts, 8)
        ctx.memory_barrier()
        return edges, sub

    def _masked(self, target: Target, mask) -> moderngl.Framebuffer:
        """``target``'s texture with the candidate mask as depth buffer (not written)."""
        key = id(target)
        self._masked_fbos[key] = mrt_framebuffer(self.res, self._masked_fbos.get(key),
                                                 target.texture, depth=mask, depth_write=False)
        return self._masked_fbos[key][0]

    def render_grow(self, cls: moderngl.Texture, passes: int = 0,
                    mask=None) -> moderngl.Texture:
        """Growth passes from the strong pixels: exact (``passes`` 0: until no change) or
        exactly ``passes`` of them (capped). With ``mask`` (``NMSPass.mask``) every pass runs
        on the candidate pixels only."""
        size = cls.size
        self.ping.ensure(size)
        self.pong.ensure(size)
        seed = self.fullscreen("hysteresis_seed.frag")
        grow = self.fullscreen("hysteresis_grow.frag")
        self.ping.fbo.clear(0.0, 0.0, 0.0, 0.0)
        self.pong.fbo.clear(0.0, 0.0, 0.0, 0.0)
        if mask is not None:
            with depth_test(self.gpu, ">"):     # candidates: mask 0 < the pass's depth 0.5
                return self._grow(cls, passes, seed, grow,
                                  lambda t: self._masked(t, mask))
        return self._grow(cls, passes, seed, grow, lambda t: t.fbo)

    def _grow(self, cls, passes: int, seed, grow, fbo_of) -> moderngl.Texture:
        seed.draw(fbo_of(self.ping), {"u_class": cls})
        src, dst = self.ping, self.pong
        exact = passes == 0
        limit = passes if not exact else 1 << 30
        last_count = -1
        done = 0
        while done < limit:
            check = exact and (done + 1) % self.CHECK_EVERY == 0
            if check:
                with self.query:
                    grow.draw(fbo_of(dst), {"u_class": cls, "u_prev": src.texture})
            else:
                grow.draw(fbo_of(dst), {"u_class": cls, "u_prev": src.texture})
            done += 1
            src, dst = dst, src
            if check:
                count = self.query.samples
                if count == last_count:
                    break
                last_count = count
        self.last_passes = done
        return src.texture
