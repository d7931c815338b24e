"""Beyond the paper: the pixel-stable camera, the flicker metric, the dither anchors and the
geometry outlines (docs/algorithm.md: "Pixel-stable camera", "Dither anchors", "Geometry
outlines"; docs/stability.md). GPU stages against their float64 references."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pixelview.bench import stability as st
from pixelview.params import ChainParams
from pixelview.chain.request import RenderRequest
from pixelview.passes.anchors import half_extent, lattice_offset, surface_uniforms
from pixelview.reference import dither as rdither
from pixelview.reference import lighting as rlight
from pixelview.reference import stable as rstable
from pixelview.reference.color import srgb_decode
from pixelview.scene.model import Scene

from scenes import item_from_mesh, primitive_scene
from tolerances import check

SIZE = (200, 128)

KEEP_ALL = RenderRequest.everything()   # every optional stage (lit, subpixel)


@pytest.fixture(scope="module")
def prims(pipeline):
    pipeline.set_scene(primitive_scene())
    yield pipeline


def snapped(projection="orthographic", **cam):
    return ChainParams().set("output", size=SIZE).set("camera", projection=projection,
                                                      snap=True, **cam)


def one_block(pipe, p):
    cam = pipe.render(p).camera
    return cam.block_world / cam.scene_radius


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
@pytest.mark.parametrize("anchor", ["block", "surface"])
def test_a_pan_by_exactly_one_block_shifts_the_output_by_exactly_one_block(prims, projection,
                                                                         anchor):
    P = 4
    p = snapped(projection).set("dither", anchor=anchor)
    d = one_block(prims, p)
    a = prims.render(p).final_rgba8()
    for dx, dy, sx, sy in ((1, 0, P, 0), (0, 1, 0, -P), (-2, 3, -2 * P, -3 * P)):
        q = p.set("camera", pan_x=dx * d, pan_y=dy * d)
        f = prims.render(q)
        assert f.camera.lattice == (dx, dy) and f.camera.pixel_offset == (dx * P, -dy * P)
        b = f.final_rgba8()
        H, W = a.shape[:2]
        # b(x, y) = a(x + sx, y + sy) wherever both are inside the image
        ys, xs = slice(max(0, -sy), min(H, H - sy)), slice(max(0, -sx), min(W, W - sx))
        ya, xa = slice(ys.start + sy, ys.stop + sy), slice(xs.start + sx, xs.stop + sx)
        assert np.array_equal(b[ys, xs], a[ya, xa]), (dx, dy)


def test_screen_anchored_dither_does_not_follow_a_snapped_pan(prims):
    p = snapped().set("dither", anchor="screen")
    d = one_block(prims, p)
    a = prims.render(p).final_rgba8()
    b = prims.render(p.set("camera", pan_x=d)).final_rgba8()
    assert not np.array_equal(b[:, :-4], a[:, 4:])      # the pattern stays, the scene moves


def test_a_sub_block_pan_changes_no_pixel_and_leaves_the_remainder_to_the_display(prims):
    p = snapped()
    d = one_block(prims, p)
    a = prims.render(p)
    ia = a.final_rgba8()
    f = prims.render(p.set("camera", pan_x=0.3 * d, pan_y=-0.45 * d))
    assert np.array_equal(f.final_rgba8(), ia)
    assert f.camera.lattice == (0, 0)
    assert np.allclose(f.camera.remainder, (0.3, -0.45))
    assert np.allclose(f.display_shift, (-0.3 * 4, -0.45 * 4))
    free = prims.render(p.set("camera", snap=False, pan_x=0.3 * d))
    assert free.display_shift == (0.0, 0.0)


def test_snapped_lighting_matches_the_reference_with_the_lens_shift(prims):
    p = snapped("perspective", yaw=-50, pitch=30)
    d = one_block(prims, p)
    p = p.set("camera", pan_x=3 * d, pan_y=-2 * d)
    f = prims.render(p, KEEP_ALL)
    cam = f.camera
    assert cam.pixel_offset == (12, 8)
    depth = f.read("depth").astype(np.float64)
    pos = rlight.reconstruct_positions(depth, cam.fovy, cam.aspect, pixel_offset=cam.pixel_offset)
    L = f.light_set
    ref = rlight.shade(srgb_decode(f.read("albedo")[..., :3].astype(np.float64)),
                       f.read("normal").astype(np.float64), pos, depth > 0,
                       cam.to_view(L.positions), L.I, L.Ip, p.lighting, cam.ortho,
                       cam.scene_radius)
    ok, msg = check("lighting", f.read("lit"), ref)
    assert ok, msg


# -- the flicker metric ------------------------------------------------------------------------

def test_flicker_metric_is_zero_for_an_exact_block_pan_and_counts_known_changes(prims):
    p = snapped().set("dither", anchor="block")
    d = one_block(prims, p)
    a = st.capture(prims.render(p))
    b = st.capture(prims.render(p.set("camera", pan_x=d)))
    c = st.spurious_change(a, b)
    assert c.spurious == 0 and c.fraction == 0.0
    # every covered pixel is tracked except those that entered at the right border
    entered = np.count_nonzero(b.depth[:, -4:] > 0)
    assert c.tracked == c.covered - entered and c.covered > 1000
    assert c.changed == np.count_nonzero(np.any(a.image != b.image, axis=-1))
    # 97 tracked pixels repainted: exactly 97 spurious changes
    rng = np.random.default_rng(0)
    ys, xs = np.nonzero(b.depth[:, :-4] > 0)
    pick = rng.choice(len(ys), 97, replace=False)
    b.image[ys[pick], xs[pick]] = 255 - b.image[ys[pick], xs[pick]]
    c2 = st.spurious_change(a, b)
    assert c2.spurious == 97 and c2.fraction == pytest.approx(97 / c.covered)


def test_flicker_metric_tracks_an_orbit_and_excludes_disocclusions(prims):
    p = ChainParams().set("output", size=SIZE).set("camera", projection="perspective")
    a = st.capture(prims.render(p))
    b = st.capture(prims.render(p.set("camera", yaw=p.camera.yaw + 0.5)))
    c = st.spurious_change(a, b)
    assert 0.9 * c.covered < c.tracked < c.covered      # a few pixels were hidden in A
    assert 0 < c.spurious < c.tracked
    same = st.spurious_change(a, a)
    assert same.spurious == 0 and same.tracked == same.covered


def test_the_reprojection_round_trips():
    from pixelview.scene.camera import fit_camera
    cam = fit_camera(ChainParams().camera, np.zeros(3), 1.0, (64, 40))
    depth = np.full((40, 64), 0.5 * (cam.near + cam.far))
    X = st.world_points(depth, cam)
    x, y, z = st.project(X, cam, (64, 40))
    assert np.allclose(x, np.arange(64)[None, :]) and np.allclose(y, np.arange(40)[:, None])
    assert np.allclose(z, depth)


# -- dither anchors -----------------------------------------------------------------------------

def _gbuffer(f):
    return f.read("depth").astype(np.float64), f.read("normal").astype(np.float64)


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_surface_anchor_matches_the_reference(prims, projection):
    p = ChainParams().set("output", size=SIZE).set("camera", projection=projection, yaw=-20) \
        .set("dither", anchor="surface", dither_size=2)
    f = prims.render(p)
    got = np.rint(f.read("dither_index")).astype(np.int64)
    depth, normal = _gbuffer(f)
    u = surface_uniforms(f.camera, p.dither)
    W, H = SIZE
    ref = rstable.surface_thresholds(depth, normal, W, H, 4, half_extent(f.camera),
                                     f.camera.ortho, u["view_to_world"], u["eye_rel"],
                                     u["cell_rel"], u["radius"], u["z_ref"])
    assert got.shape == ref.shape and set(np.unique(got)) <= set(range(1, 65))
    assert np.count_nonzero(got != ref) <= 1e-3 * got.size + 1
    assert len(np.unique(got[depth[2::4, 2::4] > 0])) > 32      # a real pattern
    # the dither with those entries is bit-exact
    want = rdither.dither(f.read("pixelated").astype(np.float64), p.dither, thresholds_map=got)
    cov = depth[2::4, 2::4] > 0
    gpix = f.read("pixelated").astype(np.float64)
    want = np.where(cov[..., None], np.floor(want * 255 + 0.5), np.floor(gpix * 255 + 0.5))
    assert np.array_equal(np.rint(f.read("dithered") * 255), want)


def test_block_anchor_matches_the_reference(prims):
    p = snapped().set("dither", anchor="block", dither_size=3)
    d = one_block(prims, p)
    p = p.set("camera", pan_x=-5 * d, pan_y=2 * d)
    f = prims.render(p)
    nbx, nby = -(-SIZE[0] // 4), -(-SIZE[1] // 4)
    ref = rstable.block_thresholds(nby, nbx, 3, lattice_offset(f.camera, nbx, nby))
    assert np.array_equal(np.rint(f.read("dither_index")).astype(np.int64), ref)


# -- geometry outlines --------------------------------------------------------------------------

def box_scene():
    b = trimesh.creation.box((1.0, 0.8, 0.6))
    return Scene(items=[item_from_mesh(b, (0.6, 0.3, 0.2), 1, smooth=False)])


def test_geometry_outline_of_a_lone_box_is_exactly_its_one_block_inner_rim(pipeline):
    pipeline.set_scene(box_scene())
    p = ChainParams().set("output", size=SIZE).set("camera", projection="orthographic", yaw=0,
                                                    pitch=0, distance=1.5) \
        .set("edge", source="none").set("pixelate", geometry_outline=True)
    f = pipeline.render(p)
    out = f.read("geometry_outline")
    outline = out[..., 0] > 0.5
    cov = f.read("depth")[2::4, 2::4] > 0
    pad = np.pad(cov, 1, constant_values=False)
    rim = cov & ~(pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:])
    assert rim.sum() > 40 and np.array_equal(outline, rim)
    assert not (out[..., 1] > 0.5).any()
    final = f.read("final_blocks")[..., :3]
    oc = np.floor(np.array(p.pixelate.outline_color) * 255 + .5) / 255
    assert np.allclose(final[outline], oc, atol=1e-6)


@pytest.mark.parametrize("projection", ["orthographic", "perspective"])
def test_geometry_outline_and_highlights_match_the_reference(prims, projection):
    p = ChainParams().set("output", size=SIZE).set("camera", projection=projection, yaw=25) \
        .set("edge", source="none").set("pixelate", geometry_outline=True, highlight=0.5)
    f = prims.render(p)
    got = f.read("geometry_outline")
    depth, normal = _gbuffer(f)
    ids = f.read("ids").astype(np.float64)
    W, H = SIZE
    o, h = rstable.geometry_outline(depth, normal, ids, W, H, 4, half_extent(f.camera),
                                    f.camera.ortho, p.edge, True)
    go, gh = got[..., 0] > 0.5, got[..., 1] > 0.5
    assert o.sum() > 50 and h.sum() > 5
    assert np.count_nonzero(go != o) <= 0.01 * o.sum() + 1
    assert np.count_nonzero(gh != h) <= 0.02 * h.sum() + 1
    # highlight blocks: the colour moved towards white, quantised without dither; bit-exact
    gpix = f.read("pixelated").astype(np.float64)
    want = rdither.dither(gpix, p.dither, highlight_mask=gh, highlight=0.5)
    cov = depth[2::4, 2::4] > 0
    want = np.where(cov[..., None], np.floor(want * 255 + 0.5), np.floor(gpix * 255 + 0.5))
    assert np.array_equal(np.rint(f.read("dithered") * 255), want)
    lum = lambda c: c @ np.array([0.299, 0.587, 0.114])
    d = f.read("dithered").astype(np.float64)
    assert lum(d[gh]).mean() > lum(gpix[gh]).mean()


def test_geometry_outline_width_and_union_with_canny(prims):
    base = ChainParams().set("output", size=SIZE).set("pixelate", geometry_outline=True)
    one = prims.render(base.set("edge", source="none")).read("outline") > 0.5
    both = prims.render(base).read("outline") > 0.5
    canny = prims.render(base.set("pixelate", geometry_outline=False)).read("outline") > 0.5
    assert np.array_equal(both, one | canny)
    f = prims.render(base.set("edge", source="none").set("pixelate", outline_width=2))
    blocks = f.read("final_blocks")[..., :3]
    oc = np.floor(np.array(base.pixelate.outline_color) * 255 + .5) / 255
    wide = np.all(np.abs(blocks - oc) < 1e-6, axis=-1)
    assert wide.sum() > 1.5 * one.sum()


def test_the_new_stages_give_the_same_frame_on_the_gl33_path(pipeline, pipeline33):
    """Anchors, the pair rule, geometry outlines and the snapped camera compile and agree on
    the OpenGL 3.3 path (GLSL 330, no compute)."""
    scene = primitive_scene()
    pipeline.set_scene(scene)
    pipeline33.set_scene(scene)
    p = snapped("perspective", yaw=40).set("dither", anchor="surface", palette="pico8") \
        .set("pixelate", geometry_outline=True, highlight=0.3)
    p = p.set("camera", pan_x=0.07)
    a, b = pipeline.render(p), pipeline33.render(p)
    for k in ("geometry_outline", "dither_index", "dithered", "final"):
        assert np.array_equal(a.read(k), b.read(k)), k


def test_anchors_and_outlines_read_a_block_resolution_gbuffer(prims):
    """lighting.resolution = block: one G-buffer texel per block (its centre pixel, unclamped),
    with the snapped camera's lens shift."""
    W, H = 202, 130                                   # partial blocks at the right and bottom
    p = ChainParams().set("output", size=(W, H)).set("lighting", resolution="block") \
        .set("camera", projection="perspective", snap=True, pan_x=0.1) \
        .set("dither", anchor="surface").set("pixelate", geometry_outline=True, highlight=0.3)
    f = prims.render(p)
    cam = f.camera
    assert cam.pixel_offset != (0, 0)
    d, n = _gbuffer(f)
    assert d.shape == (33, 51)
    u = surface_uniforms(cam, p.dither)
    ref = rstable.surface_thresholds(d, n, W, H, 4, half_extent(cam), cam.ortho,
                                     u["view_to_world"], u["eye_rel"], u["cell_rel"],
                                     u["radius"], u["z_ref"], cam.pixel_offset)
    assert np.count_nonzero(np.rint(f.read("dither_index")) != ref) <= 2
    o, h = rstable.geometry_outline(d, n, f.read("ids"), W, H, 4, half_extent(cam), cam.ortho,
                                    p.edge, True, cam.pixel_offset)
    g = f.read("geometry_outline")
    assert o.sum() > 30 and np.count_nonzero((g[..., 0] > 0.5) != o) <= 2
    assert np.count_nonzero((g[..., 1] > 0.5) != h) <= 2
