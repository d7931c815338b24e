"""Surface texels (``pixelate.grid`` 'surface'; pixelview/chain/texels.py, docs/algorithm.md "Surface
texels"): the G-buffer's snapped attributes against the float64 reference
(``reference.texels.snapped_attributes``), one colour and one dither entry per texel, the
per-pixel parameters the chain runs with, the refusal on a 2-D image, and an orbit that keeps
far more pixels than the screen grid.

Tolerances: the snapped view-space normal within 2e-4 and the albedo codes within 1 on 99 % of
the covered pixels (float32 derivatives and texel borders: a pixel whose plane coordinate lies
on a texel border in float32 may take the neighbour texel, a pixel on the quad's diagonal the
other triangle's plane); one colour per texel on 99 % of the texels."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.bench import stability as st
from pixelview.errors import ParamError
from pixelview.params import ChainParams
from pixelview.reference import stable as rstable
from pixelview.reference import texels as rtex
from pixelview.reference.color import srgb_encode
from pixelview.reference.dither import BAYER_PAPER
from pixelview.chain.request import RenderRequest
from pixelview.scene.model import DrawItem, Material, Scene
from pixelview.chain.texels import surface_grid

from scenes import primitive_scene

SIZE = (160, 112)
KEEP = RenderRequest(keep=("lit",))


def quad_scene() -> Scene:
    """Two triangles on the ground (y = 0), their vertex normals tilted apart and their vertex
    colours different: every attribute varies across a texel."""
    pos = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], np.float32)
    nrm = np.array([[0.3, 1, 0.1], [-0.2, 1, 0.25], [0.1, 1, -0.3], [-0.25, 1, -0.1]],
                   np.float32)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    col = np.array([[0.9, 0.1, 0.1, 1], [0.1, 0.9, 0.1, 1], [0.1, 0.1, 0.9, 1],
                    [0.9, 0.9, 0.1, 1]], np.float32)
    idx = np.array([[0, 2, 1], [0, 3, 2]], np.uint32)     # counter-clockwise seen from +y
    item = DrawItem(name="quad", positions=pos, normals=nrm, indices=idx,
                    transform=np.eye(4), material=Material(base_color=(1, 1, 1, 1)),
                    colors=col, object_id=1)
    return Scene(items=[item], source="quad")


def _params(projection="orthographic", P=4):
    return (ChainParams().set("output", size=SIZE)
            .set("camera", projection=projection, yaw=20, pitch=40)
            .set("pixelate", grid="surface", pixel_size=P, outline=False)
            .set("edge", source="none").set("dither", mode="none"))


def _pixel_triangles(p, item):
    """The triangle (0 / 1, -1: none) of the quad each anchor point lies on, by its
    barycentric coordinates on the ground plane, and how far inside it is."""
    v = item.positions.astype(np.float64)[item.indices.astype(np.int64)]      # 2 x 3 x 3
    tri = np.full(p.shape[0], -1)
    for k in range(2):
        q = p[:, [0, 2]]
        a, b, c = (v[k, i, [0, 2]] for i in range(3))
        m = np.stack([b - a, c - a], axis=1)
        uv = np.linalg.solve(m, (q - a).T).T
        lam = np.column_stack([1 - uv.sum(1), uv])
        tri[(lam.min(1) >= 0) & (tri < 0)] = k
    return tri


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_snapped_attributes_match_the_reference(pipeline, projection):
    scene = quad_scene()
    pipeline.set_scene(scene)
    params = _params(projection)
    f = pipeline.render(params, KEEP)
    cam = f.camera
    depth = f.read("depth").astype(np.float64)
    cov = depth > 0
    world = st.world_points(depth, cam)[cov]
    anchor = world - pipeline.scene.rest_center
    item = scene.items[0]
    tri = _pixel_triangles(world, item)
    ok = tri >= 0
    nrm = item.normals.astype(np.float64)
    axis = rtex.dominant_axis(np.ones((len(tri), 1)) * [0.0, 1.0, 0.0])
    cell = rstable.texel_cell(cam, params.pixelate.pixel_size)
    v = item.positions.astype(np.float64)[item.indices.astype(np.int64)]
    tri_p = v[tri.clip(0)] - pipeline.scene.rest_center
    tri_n = nrm[item.indices.astype(np.int64)][tri.clip(0)]
    tri_c = item.colors.astype(np.float64)[item.indices.astype(np.int64)][tri.clip(0)]
    ref_n = rtex.snapped_attributes(tri_p, tri_n, anchor, axis, cell)
    mv = cam.model_view(item.transform)
    ref_n = ref_n @ np.linalg.inv(mv[:3, :3])            # (inverse transpose) applied to rows
    ref_n /= np.linalg.norm(ref_n, axis=1, keepdims=True)
    got_n = f.read("texel_normal")[..., :3][cov].astype(np.float64)
    n_ok = np.abs(got_n - ref_n).max(axis=1) <= 2e-4
    ref_c = rtex.snapped_attributes(tri_p, tri_c, anchor, axis, cell)[:, :3]
    ref_codes = np.floor(255.0 * srgb_encode(np.clip(ref_c, 0.0, 1.0)) + 0.5)
    got_codes = np.round(255.0 * f.read("albedo")[..., :3][cov].astype(np.float64))
    c_ok = np.abs(got_codes - ref_codes).max(axis=1) <= 1
    assert ok.mean() > 0.99
    assert (n_ok & ok).sum() >= 0.99 * ok.sum(), (n_ok & ok).mean()
    assert (c_ok & ok).sum() >= 0.99 * ok.sum(), (c_ok & ok).mean()


def test_each_texel_shows_one_colour_and_one_dither_entry(pipeline):
    scene = quad_scene()
    pipeline.set_scene(scene)
    params = _params().set("dither", mode="bayer")
    f = pipeline.render(params)
    cam = f.camera
    depth = f.read("depth").astype(np.float64)
    cov = depth > 0
    world = st.world_points(depth, cam)[cov]
    tri = _pixel_triangles(world, scene.items[0])
    ij = rtex.texel_index(world - pipeline.scene.rest_center, np.ones(len(tri), int),
                          rstable.texel_cell(cam, 4))
    img = f.final_rgba8()[..., :3][cov].astype(np.int64)
    entry = f.read("dither_index")[cov].astype(np.float64).round().astype(np.int64)
    assert np.mean(entry == BAYER_PAPER[ij[:, 1] % 8, ij[:, 0] % 8]) > 0.99
    key = (tri * 1_000_003 + ij[:, 0]) * 1_000_003 + ij[:, 1]
    colour = (img[:, 0] << 16) | (img[:, 1] << 8) | img[:, 2]
    groups = {}
    for k, c in zip(key.tolist(), colour.tolist()):
        groups.setdefault(k, set()).add(c)
    single = np.mean([len(v) == 1 for v in groups.values()])
    assert len(groups) > 50 and single > 0.99, (len(groups), single)


def test_the_chain_runs_per_pixel_with_the_texels_parameters():
    p = ChainParams().set("pixelate", grid="surface", pixel_size=4, outline_width=2) \
        .set("dither", anchor="world", dither_size=2)
    run, texel = surface_grid(p)
    assert texel == 4
    assert run.pixelate.pixel_size == 1 and run.pixelate.outline_width == 8
    assert run.dither.anchor == "surface" and run.dither.dither_size == 8
    assert run.edge.source == "geometry"
    assert surface_grid(p.set("edge", source="none"))[0].edge.source == "none"
    big = surface_grid(p.set("pixelate", pixel_size=32))[0]
    assert big.pixelate.outline_width == 8 and big.dither.dither_size == 64  # schema bounds
    same, none = surface_grid(ChainParams())
    assert none == 0 and same == ChainParams()


def test_a_2d_image_is_refused(pipeline):
    img = np.zeros((32, 32, 3), np.uint8)
    with pytest.raises(ParamError, match="needs a 3-D model"):
        pipeline.stylize(img, ChainParams().set("pixelate", grid="surface"))


def test_an_orbit_keeps_the_texels_on_the_surfaces(pipeline):
    """0.5 degree yaw steps of the primitives (orthographic, snapped camera, plain
    quantisation, no outlines): the surface texels change a fraction of what the screen grid
    changes (docs/stability.md, "The continuous orbit")."""
    pipeline.set_scene(primitive_scene())
    base = st.bench_params((240, 160), "orthographic", True, "screen") \
        .set("dither", mode="none").set("pixelate", outline=False).set("edge", source="none")
    screen, *_ = st.run_sequence(pipeline, base, "orbit", 4)
    texels, *_ = st.run_sequence(pipeline, base.set("pixelate", grid="surface"), "orbit", 4)
    assert screen > 0.02
    assert texels < 0.5 * screen, (texels, screen)
