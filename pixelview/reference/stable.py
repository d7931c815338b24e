"""Stages 8b and 9a of ``docs/algorithm.md`` in float64: geometry outlines one block wide
("Geometry outlines") and the dither anchors ("Dither anchors").

Both work on the G-buffer sampled at the block centres: ``block_samples`` picks those samples
(pixel ``min(b P + P // 2, size - 1)``, or every texel of a block-resolution G-buffer) and
reconstructs their view-space positions as the lighting does (stage 0).
"""

from __future__ import annotations

import math

import numpy as np

from .dither import BAYER_PAPER


def block_centres(W: int, H: int, P: int, block_gbuffer: bool = False):
    """Centre pixel columns (nbx,) and rows (nby,) of the block grid. A block-resolution
    G-buffer samples ``b P + P // 2`` unclamped (``Camera.raster_proj``)."""
    nbx, nby = -(-W // P), -(-H // P)
    cx, cy = np.arange(nbx) * P + P // 2, np.arange(nby) * P + P // 2
    if not block_gbuffer:
        cx, cy = np.minimum(cx, W - 1), np.minimum(cy, H - 1)
    return cx, cy


def block_samples(depth, normal, ids, W: int, H: int, P: int, half_extent, ortho: bool,
                  pixel_offset=(0, 0)):
    """``(z, n, id, p)`` at the block centres (nby x nbx [x 3]) from a full-resolution (H x W)
    or block-resolution (nby x nbx, P > 1) G-buffer; ``p`` = view-space positions (pixel
    ``c`` reconstructed as pixel ``c + pixel_offset`` of the unshifted frustum, the lens shift
    of a snapped camera)."""
    z = np.asarray(depth, np.float64)
    nby, nbx = -(-H // P), -(-W // P)
    block_gb = z.shape == (nby, nbx) and P > 1
    cx, cy = block_centres(W, H, P, block_gb)
    if block_gb:
        zs = z
        ns = np.asarray(normal, np.float64).reshape(nby, nbx, 3)
        ids_s = None if ids is None else np.asarray(ids).reshape(nby, nbx)
    else:
        zs = z[cy[:, None], cx[None, :]]
        ns = np.asarray(normal, np.float64).reshape(H, W, 3)[cy[:, None], cx[None, :]]
        ids_s = None if ids is None else np.asarray(ids).reshape(H, W)[cy[:, None], cx[None, :]]
    ndx = (cx + pixel_offset[0] + 0.5) / W * 2.0 - 1.0
    ndy = 1.0 - (cy + pixel_offset[1] + 0.5) / H * 2.0
    hx, hy = half_extent
    X = np.broadcast_to(ndx[None, :] * hx, zs.shape)
    Y = np.broadcast_to(ndy[:, None] * hy, zs.shape)
    if not ortho:
        X, Y = X * zs, Y * zs
    p = np.stack([X, Y, -zs], axis=-1)
    return zs, ns, ids_s, p


def _kind(za, zb, na, nb, ia, ib, pa, pb, depth_threshold, cos_normal, use_ids, highlight):
    """0 continuous, 1 outline, 2 convex crease (with ``highlight``): block_outline.frag."""
    ca, cb = za > 0, zb > 0
    out = np.zeros(za.shape, dtype=np.int64)
    both = ca & cb
    one = ca != cb
    out[one] = 1
    rest = both.copy()
    if use_ids and ia is not None:
        idj = both & (ia != ib)
        out[idj] = 1
        rest &= ~idj
    d = pb - pa
    has_a = np.sum(na * na, axis=-1) > 0
    has_b = np.sum(nb * nb, axis=-1) > 0
    dz = np.abs(za - zb)
    da = np.where(has_a, np.abs(np.sum(na * d, axis=-1)), dz)
    db = np.where(has_b, np.abs(np.sum(nb * d, axis=-1)), dz)
    dep = rest & (np.maximum(da, db) > depth_threshold * np.minimum(za, zb))
    out[dep] = 1
    rest &= ~dep
    crease = rest & has_a & has_b & (np.sum(na * nb, axis=-1) < cos_normal)
    convex = np.sum((na - nb) * (pa - pb), axis=-1) > 0
    out[crease] = np.where(highlight & convex[crease], 2, 1)
    return out


def geometry_outline(depth, normal, ids, W: int, H: int, P: int, half_extent, ortho: bool,
                     edge_params, highlight: bool, pixel_offset=(0, 0)):
    """Stage 8b: ``(outline, highlight)`` block masks (nby x nbx bool). Two 4-neighbour blocks
    are discontinuous where exactly one is background, their ids differ
    (``edge.object_ids``), either centre sample lies farther than ``depth_threshold * min(z)``
    from the other's tangent plane (``|n . (p_b - p_a)|``; ``|z_a - z_b|`` for a zero normal),
    or their normals differ by more than ``normal_threshold`` (a crease; convex where
    ``(n_a - n_b) . (p_a - p_b) > 0``). The nearer block of the pair is marked (background is
    infinitely far; equal depths mark the upper / left block). With ``highlight``, a block marked
    only by convex creases is a highlight block, else an outline block."""
    z, n, idv, p = block_samples(depth, normal, ids, W, H, P, half_extent, ortho, pixel_offset)
    nby, nbx = z.shape
    cos_t = math.cos(math.radians(edge_params.normal_threshold))
    zf = np.where(z > 0, z, np.inf)
    outline = np.zeros((nby, nbx), dtype=bool)
    high = np.zeros((nby, nbx), dtype=bool)
    for sa, sb in (((slice(None), slice(0, nbx - 1)), (slice(None), slice(1, nbx))),
                   ((slice(0, nby - 1), slice(None)), (slice(1, nby), slice(None)))):
        k = _kind(z[sa], z[sb], n[sa], n[sb], None if idv is None else idv[sa],
                  None if idv is None else idv[sb], p[sa], p[sb], edge_params.depth_threshold,
                  cos_t, edge_params.object_ids, highlight)
        a_near = zf[sa] <= zf[sb]          # ties: the upper / left block (a)
        for cls, mask in ((1, outline), (2, high)):
            hit = k == cls
            mask[sa] |= hit & a_near
            mask[sb] |= hit & ~a_near
    return outline, high & ~outline


def block_thresholds(nby: int, nbx: int, dither_size: int, offset) -> np.ndarray:
    """Anchor 'block': the entry of eq. (10) at the world lattice block ``b + offset``
    (positive modulo; cells of DitherSize blocks)."""
    ox, oy = offset
    wx = (np.arange(nbx) + ox) // dither_size
    wy = (np.arange(nby) + oy) // dither_size
    return BAYER_PAPER[(wy % 8)[:, None], (wx % 8)[None, :]]


def surface_thresholds(depth, normal, W: int, H: int, P: int, half_extent, ortho: bool,
                       view_to_world, eye_rel, cell_rel: float, radius: float,
                       z_ref: float, pixel_offset=(0, 0)) -> np.ndarray:
    """Anchor 'surface': per block, the world position ``p`` (relative to the scene centre) and
    world normal of the centre sample; coordinates ``(y, z)``, ``(x, z)`` or ``(x, y)`` of ``p``
    for a dominant normal axis x, y or z (ties: x, then y); cells of world size
    ``radius * 2^ceil(log2(r))``, ``r = cell_rel`` (orthographic) or ``cell_rel z / z_ref``
    (perspective); the entry ``Mr[(j mod 8) 8 + (i mod 8)]`` of cell ``(i, j)``. Background
    blocks get 1 (they are not dithered)."""
    z, n, _, p = block_samples(depth, normal, None, W, H, P, half_extent, ortho, pixel_offset)
    R = np.asarray(view_to_world, np.float64)
    pw = p @ R.T + np.asarray(eye_rel, np.float64)
    nw = np.abs(n @ R.T)
    ax = np.where((nw[..., 0] >= nw[..., 1]) & (nw[..., 0] >= nw[..., 2]), 0,
                  np.where(nw[..., 1] >= nw[..., 2], 1, 2))
    out = _cell_entries(pw, ax, z, ortho, cell_rel, radius, z_ref)
    return np.where(z > 0, out, 1)


def texel_cell(camera, texel: int) -> float:
    """The world size of a surface texel of ``texel`` pixels (``pixelate.grid`` 'surface',
    pixelview/chain/texels.py): the surface anchor's cell at any depth in orthographic, i.e.
    ``radius 2^ceil(log2(texel s / radius))`` with ``s`` one pixel's world size at the target
    depth (``camera.block_world`` of the per-pixel camera)."""
    r = camera.scene_radius
    return r * 2.0 ** math.ceil(math.log2(texel * camera.block_world / r))


def _cell_entries(p, ax, z, ortho: bool, cell_rel: float, radius: float, z_ref: float):
    """The matrix entry of the cell holding ``p`` on the plane of dominant axis ``ax`` (the
    surface rule of ``surface_thresholds``)."""
    u = np.where(ax == 0, p[..., 1], p[..., 0])
    v = np.where(ax == 2, p[..., 1], p[..., 2])
    rel = cell_rel if ortho else cell_rel * (np.where(z > 0, z, z_ref) / z_ref)
    cell = radius * np.exp2(np.ceil(np.log2(rel)))
    i = np.floor(u / cell).astype(np.int64)
    j = np.floor(v / cell).astype(np.int64)
    return BAYER_PAPER[j % 8, i % 8]


def model_thresholds(anchor, depth, W: int, H: int, P: int, ortho: bool, cell_rel: float,
                     radius: float, z_ref: float, dither_size: int) -> np.ndarray:
    """Anchor 'surface' on a posed scene: as ``surface_thresholds`` with the G-buffer's model
    anchor (``anchor``: H x W x 4, the rest-pose position relative to the scene's rest centre
    and 1 + its dominant normal axis, 0 = none) in place of the posed world position. A block
    without a finite anchor gets the screen anchor's entry ``Mr`` of block ``b / DitherSize``;
    background blocks 1."""
    a, z = np.asarray(anchor, np.float64), np.asarray(depth, np.float64)
    nby, nbx = -(-H // P), -(-W // P)
    if not (z.shape == (nby, nbx) and P > 1):      # a full-resolution G-buffer
        cx, cy = block_centres(W, H, P)
        a, z = a[cy][:, cx], z[cy][:, cx]
    p, ax = a[..., :3], np.rint(a[..., 3]).astype(np.int64) - 1
    ok = (ax >= 0) & np.isfinite(p).all(axis=-1)
    p = np.where(ok[..., None], p, 0.0)
    by, bx = np.meshgrid(np.arange(nby), np.arange(nbx), indexing="ij")
    screen = BAYER_PAPER[(by // dither_size) % 8, (bx // dither_size) % 8]
    out = np.where(ok, _cell_entries(p, ax, z, ortho, cell_rel, radius, z_ref), screen)
    return np.where(z > 0, out, 1)
