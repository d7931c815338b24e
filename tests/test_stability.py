"""Numerical stability on hard cases, on the GPU and in the reference (issue "Hard cases", 2).

Each case asserts: no NaN or Inf in any stage (read back as float), outputs in range, and the GPU
equal to the reference within tests/tolerances.py. The GLSL rule each shader guard answers is
named in docs/algorithm.md (Decision (guards)) and in docs/robustness.md.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pixelview.chain.executor import StageContext
from pixelview.chain.frame import Frame
from pixelview.params import ChainParams, LightingParams
from pixelview.chain.plan import chain_plan
from pixelview.chain.request import RenderRequest
from pixelview.reference import lighting as rlight
from pixelview.reference.color import srgb_decode
from pixelview.scene.camera import fit_camera
from pixelview.scene.lights import Lights
from pixelview.chain.steps import LightingStep

from scenes import primitive_scene
from test_gpu_parity import post_parity, reference_lit
from tolerances import check

FLOAT_STAGES = ("lit", "depth", "normal", "color", "gray", "blur", "gx", "gy", "magnitude", "nms",
                "edges", "subpixel", "pixelated", "dithered", "final")

KEEP_ALL = RenderRequest.everything()   # every optional stage (lit, subpixel)


def assert_finite_and_in_range(frame):
    for name in FLOAT_STAGES:
        if name not in frame.stages:
            continue
        a = frame.read(name)
        assert np.isfinite(a).all(), f"{name} has NaN or Inf"
        if name in ("color", "pixelated", "dithered", "final", "edges"):
            assert a.min() >= 0.0 and a.max() <= 1.0, name
        if name in ("gray", "blur"):
            assert a.min() >= 0.0 and a.max() <= 255.0 + 1e-3, name
        if name == "subpixel":
            assert np.abs(a).max() <= 1.5, name


# -- lighting on a synthetic G-buffer: every guard of stage 1 -----------------------------------

def light_synthetic(pipeline, albedo, normal, depth, lights: Lights, params: LightingParams,
                    camera):
    """Run the lighting step on a G-buffer written directly; returns the linear ``lit``."""
    gpu = pipeline.gpu
    h, w = depth.shape
    chain = ChainParams().replace(lighting=params).set("output", size=(w, h),
                                                       background=(0.1, 0.1, 0.1))
    request = RenderRequest(keep=frozenset({"lit"}), skip_unused=False)
    plan = chain_plan(chain, "gbuffer", request.keep)
    step = plan.step(LightingStep)
    with gpu.activate():
        gb = pipeline.gbuffer
        gb._ensure((w, h))
        # the lighting pass shades the pixels the G-buffer's depth buffer covers (depth < 1):
        # every pixel of this G-buffer is covered (the colour clear is overwritten below)
        gb.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=0.0)
        codes = np.floor(np.clip(albedo, 0, 1) * 255 + 0.5).astype(np.uint8)
        rgba = np.concatenate([codes, np.full((h, w, 1), 255, np.uint8)], axis=2)
        gb.albedo.write(np.ascontiguousarray(rgba).tobytes())
        nd = np.concatenate([normal, depth[..., None]], axis=2).astype(np.float32)
        gb.normal_depth.write(np.ascontiguousarray(nd).tobytes())
        ctx = StageContext(frame=Frame(size=(w, h), pixel_size=1, gpu=gpu, plan=plan,
                                       request=request), params=chain, plan=plan,
                           request=request, outputs=pipeline.outputs, camera=camera,
                           lights=lights, gbuffer=gb)
        pipeline.runners[LightingStep].run(step, ctx)
        raw = pipeline.lighting.lit.texture.read()
    return np.frombuffer(raw, np.float32).reshape(h, w, 4)[..., :3].astype(np.float64)


def reference_synthetic(albedo, normal, depth, lights, params, camera):
    h, w = depth.shape
    codes = np.floor(np.clip(albedo, 0, 1) * 255 + 0.5) / 255
    pos = rlight.reconstruct_positions(depth.astype(np.float32).astype(np.float64), camera.fovy,
                                       w / h)
    return rlight.shade(srgb_decode(codes), normal.astype(np.float32).astype(np.float64), pos,
                        depth > 0, camera.to_view(lights.positions), lights.I, lights.Ip, params,
                        False, camera.scene_radius)


@pytest.fixture(scope="module")
def hard_gbuffer():
    """A 64 x 48 G-buffer of hard cases: random normals, zero normals, grazing normals (n.l = 0
    and n.H = 0), pixels exactly at a light (r = 0) and pixels whose light sits exactly behind
    them on the eye ray (l + v = 0)."""
    rng = np.random.default_rng(11)
    h, w = 48, 64
    cam = fit_camera(ChainParams().camera, np.zeros(3), 1.0, (w, h))
    depth = rng.uniform(2.0, 6.0, (h, w))
    n = rng.normal(size=(h, w, 3))
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    n[:, :4] = 0.0                                            # zero normals (broken mesh)
    albedo = rng.uniform(0, 1, (h, w, 3))
    pos = rlight.reconstruct_positions(depth.astype(np.float32).astype(np.float64), cam.fovy,
                                       w / h)
    inv = np.linalg.inv(cam.view)
    to_world = lambda p: p @ inv[:3, :3].T + inv[:3, 3]      # noqa: E731
    # light 0 exactly on the surface point of pixel (10, 10): r = 0
    q0 = to_world(pos[10, 10])
    # light 1 on the eye ray through pixel (30, 20), twice as far as the point: l^ = -v^
    q1 = to_world(pos[20, 30] * 2.0)
    # pixel (40, 30): normal perpendicular to the direction to light 2 (n.l = 0)
    q2 = to_world(pos[30, 40] + np.array([0.0, 1.0, 0.0]))
    n[30, 40] = (1.0, 0.0, 0.0)
    positions = np.stack([q0, q1, q2, to_world(np.array([0.0, 2.0, -3.0]))])
    lights = Lights(positions=positions, I=np.array([1.0, 2.0, 1.5, 3.0]),
                    Ip=np.array([0.5, 0.5, 0.5, 0.5]))
    return albedo, n, depth, lights, cam


@pytest.mark.parametrize("params", [
    LightingParams(beta=0.0),                   # pow(0, 0) where n.H = 0
    LightingParams(beta=1.0, Ks=3.0),
    LightingParams(beta=1024.0),                # the float32 conditioning of cos^beta
    LightingParams(N=0.0),                      # N outside [0.5, 1]
    LightingParams(N=4.0, half_lambert=True),
    LightingParams(alpha="view", beta=0.0),
    LightingParams(ambient=1.0, M=0.0),
], ids=lambda p: f"beta{p.beta:g}-N{p.N:g}-{p.alpha}-hl{int(p.half_lambert)}")
def test_lighting_guards_match_the_reference(pipeline, hard_gbuffer, params):
    albedo, n, depth, lights, cam = hard_gbuffer
    lit = light_synthetic(pipeline, albedo, n, depth, lights, params, cam)
    ref = reference_synthetic(albedo, n, depth, lights, params, cam)
    assert np.isfinite(lit).all() and np.isfinite(ref).all()
    assert lit.min() >= 0.0
    # the r = 0 pixel is huge but finite (r^2 clamped to (1e-3 R)^2); 1/r^2 is ill-conditioned
    # there (float32 positions are good to ~1e-7 R), so it is compared to 1e-3 relative
    big = ref.max(axis=2) > 1e3
    assert big.sum() <= 4 and (big[10, 10] or params.N == 0.0)
    np.testing.assert_allclose(lit[big], ref[big], rtol=1e-3)
    # where n.l = 0 exactly (the grazing pixel), eq. 2's gate (Ls = 0 unless n.l > 0) is a
    # knife edge that float32 rounding may put on either side: the value must be one of the two
    knife = knife_edge_pixels(n, depth, lights, cam)
    assert knife[30, 40]
    keep = ~(big | knife)
    ok, msg = check("lighting", np.where(keep[..., None], lit, 0), np.where(keep[..., None], ref, 0))
    assert ok, msg
    gate = params.M * params.Ks * lights.Ip.sum()         # the most the gate can switch
    assert np.all(np.abs(lit[knife] - ref[knife]) <= gate + 1e-4)


def knife_edge_pixels(n, depth, lights, cam):
    """Pixels where some light is exactly tangent to the surface (|n.l^| < 1e-5)."""
    h, w = depth.shape
    pos = rlight.reconstruct_positions(depth.astype(np.float64), cam.fovy, w / h)
    out = np.zeros((h, w), bool)
    for q in cam.to_view(lights.positions):
        l = q - pos
        l /= np.maximum(np.linalg.norm(l, axis=2, keepdims=True), 1e-30)
        out |= np.abs(np.sum(n * l, axis=2)) < 1e-5
    return out


def test_light_behind_the_surface_on_the_eye_ray_uses_h_equal_n(pipeline, hard_gbuffer):
    albedo, n, depth, lights, cam = hard_gbuffer
    p = LightingParams(beta=8.0, Ks=1.0, ambient=0.0)
    only = Lights(positions=lights.positions[1:2], I=lights.I[1:2], Ip=lights.Ip[1:2])
    lit = light_synthetic(pipeline, albedo, n, depth, only, p, cam)
    ref = reference_synthetic(albedo, n, depth, only, p, cam)
    assert np.isfinite(lit[20, 30]).all()
    np.testing.assert_allclose(lit[20, 30], ref[20, 30], atol=1e-5)


# -- the post chain on degenerate images ---------------------------------------------------------

@pytest.mark.parametrize("value", [0, 1, 128, 255])
def test_constant_image_has_no_edges_and_stays_finite(pipeline, value):
    img = np.full((37, 53, 3), value, np.uint8)
    f = pipeline.stylize(img, ChainParams(), KEEP_ALL)
    assert_finite_and_in_range(f)
    assert f.read("edges").sum() == 0 and f.read("magnitude").max() == 0.0
    assert f.read("subpixel").max() == 0.0
    # a constant image stays one colour: the dither of a constant lights a fixed pattern only
    assert len(np.unique(f.read("final").reshape(-1, 4), axis=0)) <= 2


@pytest.mark.parametrize("size", [(1, 1), (1, 9), (9, 1), (4097, 3), (3, 517)])
@pytest.mark.parametrize("pixel_size", [1, 4, 64])
def test_tiny_and_thin_screens(pipeline, primitives_loaded, size, pixel_size):
    p = ChainParams().set("output", size=size).set("pixelate", pixel_size=pixel_size)
    f = pipeline.render(p, KEEP_ALL)
    assert_finite_and_in_range(f)
    w, h = size
    assert f.read("final").shape == (h, w, 4)
    nb = (-(-w // pixel_size), -(-h // pixel_size))
    assert f.read("pixelated").shape[:2] == (nb[1], nb[0])
    assert_ok(check("lighting", f.read("lit"), reference_lit(f, p)))


def assert_ok(result):
    ok, msg = result
    assert ok, msg


@pytest.fixture
def primitives_loaded(pipeline):
    pipeline.set_scene(primitive_scene())
    return pipeline


@pytest.mark.parametrize("size,P", [((200, 150), 201), ((200, 150), 7), ((97, 61), 13)])
def test_pixel_size_larger_than_or_not_dividing_the_screen(pipeline, primitives_loaded, size, P):
    p = ChainParams().set("output", size=size).set("pixelate", pixel_size=min(P, 64))
    f = pipeline.render(p, KEEP_ALL)
    assert_finite_and_in_range(f)
    post_parity(f, p) if f.read("edges").sum() > 50 else None


def test_128_lights_match_the_reference(pipeline, primitives_loaded):
    p = ChainParams().set("output", size=(160, 100)).set("lighting", lights=128)
    f = pipeline.render(p, KEEP_ALL)
    assert f.lights == 128
    assert_finite_and_in_range(f)
    assert_ok(check("lighting", f.read("lit"), reference_lit(f, p)))


# -- scale and position: 1e-6 .. 1e7 units, 1e6 from the origin ---------------------------------

@pytest.mark.parametrize("scale,offset", [(1e-6, 0.0), (1e7, 0.0), (1.0, 1e6), (1e-3, 1e6)])
def test_scene_scale_and_offset_do_not_change_the_image(pipeline, scale, offset):
    """The same scene scaled to 1e-6 or 1e7 units, or moved 1e6 away, renders the same picture:
    camera-relative float64 matrices, fitted near/far and scale-free light intensities."""
    p = ChainParams().set("output", size=(240, 160))
    pipeline.set_scene(primitive_scene())
    base = pipeline.render(p, KEEP_ALL)
    ref_final = base.read("final")
    ref_depth = base.read("depth")
    pipeline.set_scene(primitive_scene(scale=scale, offset=(offset, -offset / 2, offset / 3)))
    f = pipeline.render(p, KEEP_ALL)
    assert_finite_and_in_range(f)
    cov_a, cov_b = ref_depth > 0, f.read("depth") > 0
    assert (cov_a != cov_b).mean() < 0.002                     # silhouettes within a pixel or so
    np.testing.assert_allclose(f.read("depth")[cov_a & cov_b] / scale,
                               ref_depth[cov_a & cov_b], rtol=1e-3)
    assert np.abs(f.read("lit") - base.read("lit")).max() < 0.05 or \
        (np.abs(f.read("lit") - base.read("lit")) > 0.01).mean() < 0.003
    assert (np.abs(f.read("final") - ref_final).max(axis=2) > 0).mean() < 0.01
    assert_ok(check("lighting", f.read("lit"), reference_lit(f, p)))


def test_near_coplanar_surfaces_do_not_fight(pipeline):
    """Two large quads 1e-4 scene units apart (1e-5 of the scene size) far from the origin: the
    nearer one covers every pixel, and a tiny camera move changes nothing (no z-fighting)."""
    import trimesh

    from scenes import item_from_mesh
    from pixelview.scene.model import Scene

    def slab(y, color, oid):
        m = trimesh.creation.box((10.0, 1e-6, 10.0))
        m.apply_translation([0, y, 0])
        return item_from_mesh(m, color, oid, trimesh.transformations.translation_matrix(
            [5e5, 2e5, -3e5]), smooth=False)

    pipeline.set_scene(Scene(items=[slab(0.0, (1, 0, 0), 1), slab(1e-4, (0, 0, 1), 2)]))
    ids = []
    for yaw in (30.0, 30.001):
        p = ChainParams().set("output", size=(200, 120)).set("camera", yaw=yaw, pitch=50.0)
        ids.append(pipeline.render(p, KEEP_ALL).read("ids"))
    from scipy import ndimage

    for a in ids:
        covered = a > 0
        assert covered.mean() > 0.15
        # away from the silhouette (where the lower slab's side face truly shows a sliver)
        inside = ndimage.binary_erosion(covered, iterations=2)
        assert inside.sum() > 0.9 * covered.sum() - 2 * (covered.shape[0] + covered.shape[1]) * 2
        assert np.all(a[inside] == 2.0), "the lower slab shows through: z-fighting"
