"""The levels of detail of an uploaded scene (``scene.lod``) on the GPU: each item's levels are
built on the builder's thread, uploaded as index buffers (over the item's own vertex buffers)
on the render thread when first drawn, one vertex array per level, all owned here and freed by
``release()``. The number of GPU objects is bounded by the levels, whatever the camera does."""

from __future__ import annotations

import numpy as np

from ..scene import lod as L

#: the per-vertex arrays of a ``DrawItem`` behind the G-buffer's attributes: a level whose
#: item draws only these gets vertex buffers of its own vertices (any other attribute: the
#: level's indices over the item's own buffers)
ATTRIBUTES = {"in_position": "positions", "in_normal": "normals", "in_uv": "uvs",
              "in_color": "colors"}
#: a level gets vertex buffers of its own only when it uses at most this share of the mesh's
#: vertices: the fine levels use most of them (igea's first: 70 %), and copies of those would
#: cost memory for little locality; the coarse ones, the levels a frame mostly draws, gain
OWN_VERTICES = 0.5


class _Mesh:
    """The levels of one mesh (instances of it share them, and their index buffers)."""

    def __init__(self, item) -> None:
        pos = item.positions
        # a skinned or morphed mesh is drawn whole: its joint weights and morph deltas would be
        # carried (a level keeps the vertices), but the error bound is measured in the rest
        # pose, and a pose can stretch a simplified triangle beyond it; a small one is whole
        whole = item.deforms or item.triangle_count < L.MIN_TRIANGLES
        self.future = (L.whole(item.indices) if whole
                       else L.BUILDER.submit(pos, item.indices, item.normals))
        if pos.shape[0]:
            lo, hi = pos.min(axis=0).astype(np.float64), pos.max(axis=0).astype(np.float64)
        else:
            lo = hi = np.zeros(3)
        self.center, self.radius = 0.5 * (lo + hi), 0.5 * float(np.linalg.norm(hi - lo))
        self.ibos: dict[int, object] = {}
        self.vbos: dict[tuple, object] = {}     # (level, attribute): a level's own vertices


class _ItemLevels:
    def __init__(self, mesh: _Mesh) -> None:
        self.mesh = mesh
        self.future, self.center, self.radius = mesh.future, mesh.center, mesh.radius
        self.vaos: dict[int, object] = {}
        self.current: int | None = None


class SceneLod:
    """Levels for every item of ``scene`` (a ``SceneGPU``); ``view(grid_height, bound)`` is what
    ``SceneGPU.draw`` asks for the vertex array of each item."""

    def __init__(self, scene) -> None:
        self.scene = scene
        self.res = scene.gpu.resources("scene lod")
        meshes: dict = {}      # by the arrays an item draws (instances share them)
        self.items = []
        for g in scene.items:
            key = (id(g.item.positions), id(g.item.indices), g.item.deforms)
            if key not in meshes:
                meshes[key] = _Mesh(g.item)
            self.items.append(_ItemLevels(meshes[key]))

    @property
    def ready(self) -> bool:
        return all(i.future.done() for i in self.items)

    def wait(self, timeout: float | None = None) -> None:
        for i in self.items:
            i.future.result(timeout)

    def levels(self, index: int) -> list | None:
        """The item's levels (finest first), or None while they are being built (or failed:
        the full mesh is drawn)."""
        f = self.items[index].future
        if not f.done() or f.exception() is not None:
            return None
        return f.result()

    def view(self, grid_height: float, bound: float) -> "LodView":
        return LodView(self, grid_height, bound)

    def vao(self, index: int, g, level: int):
        il = self.items[index]
        if level == 0:
            return g.vao
        vao = il.vaos.get(level)
        if vao is None:
            lv = self.levels(index)[level]
            own = (lv.vertices is not None
                   and lv.vertices.size <= OWN_VERTICES * g.item.positions.shape[0]
                   and all(c[2] in ATTRIBUTES for c in g.content))
            key = level if own else (level, "over the item's buffers")
            ibo = il.mesh.ibos.get(key)
            if ibo is None:
                ibo = self.res.buffer(np.ascontiguousarray(lv.local if own else lv.indices,
                                                           np.uint32))
                il.mesh.ibos[key] = ibo
            content = [self._vertices(il.mesh, level, lv, g.item, c) for c in g.content] \
                if own else g.content
            vao = self.res.vertex_array(g.program, content, index_buffer=ibo)
            il.vaos[level] = vao
        return vao

    def _vertices(self, mesh: _Mesh, level: int, lv, item, entry) -> tuple:
        """``entry`` (buffer, format, attribute) of the item's vertex array, for the level's
        own vertices (uploaded once per mesh and level: instances share them)."""
        _, fmt, name = entry
        buf = mesh.vbos.get((level, name))
        if buf is None:
            data = getattr(item, ATTRIBUTES[name])[lv.vertices]
            buf = self.res.buffer(np.ascontiguousarray(data, np.float32))
            mesh.vbos[(level, name)] = buf
        return buf, fmt, name

    def release(self) -> None:
        self.res.release()
        for i in self.items:
            i.vaos.clear()
            i.mesh.ibos.clear()
            i.mesh.vbos.clear()


class LodView:
    """One frame's choice: the block grid's height and the error bound in blocks."""

    def __init__(self, lod: SceneLod, grid_height: float, bound: float) -> None:
        self.lod, self.grid_height, self.bound = lod, float(grid_height), float(bound)

    def pick(self, index: int, g, camera) -> tuple[object, int]:
        """The vertex array to draw item ``index`` with, and its triangle count."""
        levels = self.lod.levels(index)
        if levels is None or len(levels) == 1:
            return g.vao, g.item.triangle_count
        il = self.lod.items[index]
        per_unit = L.blocks_per_unit(camera, g.item.transform, il.center, il.radius,
                                     self.grid_height)
        k = L.choose([lv.error for lv in levels], per_unit, self.bound, il.current,
                     levels[0].triangle_count, L.projected_area(il.radius, per_unit))
        il.current = k
        return self.lod.vao(index, g, k), levels[k].triangle_count
