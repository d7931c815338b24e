"""Level of detail at the block grid (issue 13): simplified index buffers for a mesh, the level
a frame needs, and a builder that makes the levels off the render thread.

A level keeps the mesh's vertices as they are and only drops triangles (meshoptimizer's
edge-collapse simplifier writes a new index buffer over the same vertex buffer), so UVs,
normals, vertex colours and any per-vertex data a later stage adds (joint weights, morph
deltas) are carried unchanged. Level k is simplified from the full mesh with an absolute error
bound of ``FINEST * 2**k`` of the mesh's extent: the bound is what selects it, not a triangle
count; the simplifier's metric weighs the vertex normals beside the positions
(``NORMAL_WEIGHT``), so a level keeps the creases whose shading the block grid still shows.
Each level is simplified from the one before, within what the bound leaves after the errors
the earlier steps realised (the first step, on the full mesh, is most of the cost).
Plain numpy, no GL; ``passes.scene_gpu`` uploads the levels.

The level a frame draws: the coarsest whose bound, projected at the nearest point of the item's
bounding sphere, is at most ``lod.error`` blocks; switched with hysteresis (a coarser level is
taken only when its projected error is below ``HYSTERESIS`` x the bound, a finer one as soon as
the current one exceeds the bound), so a zoom that hovers near a threshold does not thrash.
docs/performance.md ("Level of detail") has the decisions and the measurements.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .simplify import simplify

#: the finest level's error bound, as a share of the mesh's extent (its AABB diagonal)
FINEST = 1.0 / 16384.0
#: levels are drawn only for a mesh with more triangles than this many per block of its
#: projected area: a coarser mesh is already "what the block grid needs" and drawn whole
DENSITY = 1.0
#: the weight of the vertex normals in the simplifier's metric: a unit normal deviation costs
#: about this many times the mesh's extent. Position error alone let a level smooth away
#: creases and cracks far below a block whose shading the block-grid Canny still draws
#: (igea at 0.5 blocks: outline recall 80-89 % against the full mesh; with 1.0, 98-99 % at
#: about twice the triangles: docs/performance.md, "Level of detail")
NORMAL_WEIGHT = 1.0
#: each level's bound is this many times the previous one's
RATIO = 2.0
#: at most this many simplified levels (the coarsest bound: FINEST * 2**(MAX_LEVELS - 1))
MAX_LEVELS = 12
#: meshes below this many triangles are drawn whole (a level would save nothing measurable)
MIN_TRIANGLES = 2000
#: a level is kept only when it has at most this share of the previous level's triangles
MIN_GAIN = 0.8
#: a coarser level is switched to when its projected error is below HYSTERESIS x the bound
HYSTERESIS = 0.7
#: levels of this many meshes are kept (keyed by the vertex and index bytes)
CACHE_SIZE = 8


@dataclass(frozen=True)
class Level:
    """One level: ``indices`` (m x 3 uint32, into the mesh's own vertices) and ``error``, the
    simplifier's absolute error bound in the mesh's local units (0 for the full mesh).
    ``vertices`` (uint32) are the mesh's vertices the level uses, in the order its triangles
    first use them, and ``local`` its indices into that list: the GPU draws a simplified level
    from vertex buffers of its own vertices only (``vertices`` None: the full mesh, drawn from
    the mesh's buffers)."""

    indices: np.ndarray
    error: float
    vertices: np.ndarray | None = None
    local: np.ndarray | None = None

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])


def compact(indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The vertices ``indices`` use, in first-use order, and the indices into that list (a
    simplified level's triangles reach across a vertex buffer of the full mesh's size: on
    llvmpipe fetching them from a compact one cut igea's 32k-triangle G-buffer pass from 4.4
    to 3.6 ms)."""
    flat = np.ascontiguousarray(indices, np.uint32).ravel()
    _, first = np.unique(flat, return_index=True)
    used = flat[np.sort(first)]
    remap = np.zeros(int(flat.max()) + 1 if flat.size else 0, np.uint32)
    remap[used] = np.arange(used.size, dtype=np.uint32)
    return used.astype(np.uint32), remap[flat].reshape(np.shape(indices))


def extent(positions: np.ndarray) -> float:
    if positions.shape[0] == 0:
        return 0.0
    return float(np.linalg.norm(positions.max(axis=0).astype(np.float64)
                                - positions.min(axis=0).astype(np.float64)))


def build_levels(positions: np.ndarray, indices: np.ndarray,
                 normals: np.ndarray | None = None) -> list[Level]:
    """The full mesh (level 0, error 0) and its simplified levels, finest first. With
    ``normals``, the simplifier's metric weighs them (``NORMAL_WEIGHT``): a collapse that bends
    the shading costs error as a move of the surface does."""
    full = Level(np.ascontiguousarray(indices, np.uint32), 0.0)
    levels = [full]
    size = extent(positions)
    if full.triangle_count < MIN_TRIANGLES or not np.isfinite(size) or size <= 0.0:
        return levels
    pos = np.ascontiguousarray(positions, np.float32)
    nrm = None if normals is None else np.ascontiguousarray(normals, np.float32)
    src, spent = full.indices.ravel(), 0.0
    for k in range(MAX_LEVELS):
        # each level from the previous one (the large input is simplified once): the errors
        # the steps realise add up, so a step may spend what the bound leaves over
        bound = size * FINEST * RATIO ** k
        dest, err = simplify(src, pos, bound - spent, nrm, NORMAL_WEIGHT)
        if dest.size < 3:
            break
        if dest.size // 3 > MIN_GAIN * levels[-1].triangle_count:
            continue          # too little gained over the level before: try a larger bound
        spent += err
        src = dest
        levels.append(Level(src.reshape(-1, 3), float(bound), *compact(src.reshape(-1, 3))))
        if dest.size // 3 < 64:
            break
    return levels


def _key(positions: np.ndarray, indices: np.ndarray, normals: np.ndarray | None) -> bytes:
    h = hashlib.blake2b(digest_size=16)
    for a in (positions, indices) + (() if normals is None else (normals,)):
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype, a.shape)).encode())
        h.update(memoryview(a).cast("B"))
    return h.digest()


class LevelBuilder:
    """Builds levels on one worker thread and keeps the last ``CACHE_SIZE`` meshes' levels
    (a reloaded model, or a fresh pipeline on the same scene, gets them at once)."""

    def __init__(self) -> None:
        self._pool: ThreadPoolExecutor | None = None
        self._cache: OrderedDict[bytes, Future] = OrderedDict()
        self._lock = threading.Lock()

    def submit(self, positions: np.ndarray, indices: np.ndarray,
               normals: np.ndarray | None = None) -> Future:
        key = _key(positions, indices, normals)
        with self._lock:
            fut = self._cache.get(key)
            if fut is not None and not (fut.done() and fut.exception() is not None):
                self._cache.move_to_end(key)
                return fut
            if self._pool is None:
                self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="lod")
            fut = self._pool.submit(build_levels, positions, indices, normals)
            self._cache[key] = fut
            while len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)
            return fut


def whole(indices: np.ndarray) -> Future:
    """A finished build of the full mesh only (a mesh that is drawn whole)."""
    f: Future = Future()
    f.set_result([Level(np.ascontiguousarray(indices, np.uint32), 0.0)])
    return f


#: the process's builder (one worker: it competes with the render thread for the CPU)
BUILDER = LevelBuilder()


def blocks_per_unit(camera, transform: np.ndarray, positions_center: np.ndarray,
                    radius: float, grid_height: float) -> float:
    """Blocks per local unit of the item at the nearest point of its bounding sphere:
    ``grid_height`` is the block grid's height (H / PixelSize)."""
    scale = float(np.linalg.norm(transform[:3, :3], 2))
    if not np.isfinite(scale) or scale <= 0.0:
        return 0.0
    world_per_block = 2.0 * camera.half_height / max(grid_height, 1e-9)
    if not camera.ortho:
        c = transform[:3, :3] @ positions_center + transform[:3, 3]
        z = float(np.linalg.norm(c - camera.eye)) - radius * scale
        world_per_block *= max(z, camera.near)
    return scale / world_per_block


def projected_area(radius: float, per_unit: float) -> float:
    """Blocks covered by a bounding sphere of ``radius`` local units at ``per_unit``."""
    r = radius * per_unit
    return float(np.pi * r * r)


def choose(errors: list[float], per_unit: float, bound: float, current: int | None,
           triangles: int = 0, area: float = 0.0) -> int:
    """The level to draw: ``errors`` in local units (finest first, errors[0] = 0),
    ``per_unit`` blocks per local unit, ``bound`` the allowed error in blocks, ``current`` the
    level drawn last (None: none yet); ``triangles`` of the full mesh over its projected
    ``area`` in blocks (with ``area`` > 0, a mesh at most DENSITY triangles a block is whole)."""
    # with hysteresis too: a mesh drawn simplified stays so until it is clearly coarse enough
    if area > 0.0 and triangles <= DENSITY * area * (HYSTERESIS if current else 1.0):
        return 0
    proj = [e * per_unit for e in errors]
    fits = max(k for k, e in enumerate(proj) if e <= bound)
    if current is None or current >= len(errors):
        return fits
    if proj[current] > bound:
        return fits                              # too coarse now: finer at once
    calm = max(k for k, e in enumerate(proj) if e <= HYSTERESIS * bound)
    return calm if calm > current else current   # coarser only with a margin
