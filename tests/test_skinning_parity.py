"""Skinning and morph targets: the G-buffer's vertex stage (read back by transform feedback,
``SceneGPU.capture``) against the float64 reference (``pixelview.reference.skinning``) on every
animated test model, for every clip, at several times, on both deform paths: the compute shader
(GL 4.5 context) and transform feedback (the GL 3.3 path).

Tolerances: positions within 2e-5 of the model's radius (float32 joint matrices and a float32
blend: about 10 ulp of the largest coordinate); normals within 0.2 degrees (the cofactor and the
exact inverse transpose differ only by a positive scale, so only float32 rounding remains)."""

from __future__ import annotations

import numpy as np
import pytest

from pixelview.reference.skinning import posed_item
from pixelview.scene.animation import pose
from pixelview.scene.readers.load import load_scene

from loader_util import MODELS

ANIMATED = MODELS / "animated"
FILES = sorted(p for p in ANIMATED.glob("*/*") if p.suffix in (".gltf", ".glb")
               and "validator" not in p.parts[-2]) if ANIMATED.is_dir() else []
FRACTIONS = (0.0, 0.37, 0.71, 1.0)
POS_TOL = 2e-5
NORMAL_TOL_DEG = 0.2


def _cases(scene):
    clips = list(range(len(scene.animations))) or [None]
    for a in clips:
        d = 0.0 if a is None else scene.animations[a].duration
        for f in FRACTIONS:
            yield a, f * d


#: (fixture, whether its deform pass is the compute shader)
PATHS = {"gl45-compute": ("pipeline", True), "gl33-feedback": ("pipeline33", False)}


@pytest.mark.skipif(not FILES, reason="no animated test models")
@pytest.mark.parametrize("gl", PATHS)
@pytest.mark.parametrize("path", FILES, ids=[p.parent.name + "/" + p.name for p in FILES])
def test_gpu_pose_matches_the_reference(path, gl, request):
    fixture, compute = PATHS[gl]
    pipeline = request.getfixturevalue(fixture)
    scene = load_scene(path)
    assert any(it.deforms for it in scene.items), "an animated test model deforms"
    pipeline.set_scene(scene)
    assert all(g.deformer.compute == compute for g in pipeline.scene.items if g.deformer)
    _, radius = scene.center_radius()
    checked = 0
    for a, t in _cases(scene):
        anim = None if a is None else scene.animations[a]
        posed = pose(scene, anim, t, bounds=False)
        pipeline.scene.pose(posed.items)
        for i, it in enumerate(posed.items):
            gp, gn = pipeline.scene.capture(i, np.eye(4))
            rp, rn = posed_item(scene, scene.items[i], anim, t)
            assert np.isfinite(gp).all() and np.isfinite(gn).all()
            err = np.abs(gp - rp).max() / radius
            assert err <= POS_TOL, f"{path.name} clip {a} t={t:.3f} item {i}: position {err:.2e}"
            ln = np.linalg.norm(gn, axis=1)
            ok = (ln > 1e-8) & (np.linalg.norm(rn, axis=1) > 0.5)
            cos = np.einsum("ij,ij->i", gn[ok] / ln[ok, None], rn[ok])
            ang = np.degrees(np.arccos(np.clip(cos, -1, 1))).max() if ok.any() else 0.0
            assert ang <= NORMAL_TOL_DEG, f"{path.name} clip {a} t={t:.3f}: normal {ang:.3f} deg"
            checked += 1
    pipeline.set_pose(None)
    assert checked


def test_the_gl33_path_skins_too(pipeline33):
    path = ANIMATED / "greenman" / "greenman.glb"
    if not path.is_file():
        pytest.skip("greenman missing")
    scene = load_scene(path)
    pipeline33.set_scene(scene)
    anim = scene.animations[2]
    pipeline33.scene.pose(pose(scene, anim, 0.4, bounds=False).items)
    gp, _ = pipeline33.scene.capture(0, np.eye(4))
    rp, _ = posed_item(scene, scene.items[0], anim, 0.4)
    assert np.abs(gp - rp).max() <= POS_TOL * scene.center_radius()[1]
