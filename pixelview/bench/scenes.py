"""The scenes of the benchmark: the bundled default scene, generated spheres of a chosen triangle
count (the paper's Table 1 bins) and real model files (``shared/testdata/models`` when present).
Everything is deterministic: generated meshes have no randomness, files are read as they are."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import PixelviewError
from ..scene.default import load_default_scene
from ..scene.readers.load import load_scene
from ..scene.model import DrawItem, Material, Scene
from ..testing.testdata import models_dir

#: real models of the triangle table, by file name under the test-data folder
MODEL_FILES = ("BoxTextured-glTF/BoxTextured.gltf", "ClearCoatTest/ClearCoatTest.gltf",
               "Spider_ascii.stl", "CesiumMilkTruck.glb", "spot.obj", "bunny.ply",
               "SheenCloth.glb", "igea.ply")


def default_scene() -> Scene:
    """The scene the viewer opens without a model (``assets/default_scene.glb``)."""
    return load_default_scene()


def _octahedron():
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return v, f


def _uv_sphere(rings: int, segments: int):
    """A UV sphere: ``2 * segments * (rings - 1)`` triangles, smooth (vertex normals = positions)."""
    th = np.linspace(0.0, math.pi, rings + 1)
    ph = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    verts = [[0.0, 1.0, 0.0]]
    for t in th[1:-1]:
        for p in ph:
            verts.append([math.sin(t) * math.cos(p), math.cos(t), math.sin(t) * math.sin(p)])
    verts.append([0.0, -1.0, 0.0])
    v = np.array(verts)
    faces = []
    s = segments
    for j in range(s):                                   # top cap
        faces.append([0, 1 + (j + 1) % s, 1 + j])
    for r in range(rings - 2):
        a0, b0 = 1 + r * s, 1 + (r + 1) * s
        for j in range(s):
            j1 = (j + 1) % s
            faces.append([a0 + j, a0 + j1, b0 + j])
            faces.append([a0 + j1, b0 + j1, b0 + j])
    last = len(v) - 1
    base = 1 + (rings - 2) * s
    for j in range(s):                                   # bottom cap
        faces.append([last, base + j, base + (j + 1) % s])
    return v, np.array(faces)


def sphere_scene(triangles: int) -> Scene:
    """One smooth sphere of about ``triangles`` triangles (8 = an octahedron), same size and
    colour at every count, so screen coverage and lighting stay the same across the bins."""
    if triangles <= 8:
        v, f = _octahedron()
    else:
        rings = max(3, int(round(math.sqrt(triangles / 4.0))))
        segments = max(3, int(round(triangles / (2.0 * (rings - 1)))))
        v, f = _uv_sphere(rings, segments)
    n = v / np.linalg.norm(v, axis=1, keepdims=True)
    item = DrawItem(name=f"sphere{len(f)}", positions=v.astype(np.float32),
                    normals=n.astype(np.float32), indices=f.astype(np.uint32),
                    transform=np.eye(4),
                    material=Material(base_color=(0.8, 0.35, 0.2, 1.0), double_sided=False),
                    object_id=1)
    return Scene(items=[item], source=f"generated sphere, {len(f)} triangles")


def testdata_dir() -> Path | None:
    """The shared model corpus (``pixelview.testing.testdata``: ``../shared/testdata`` beside the
    repository or ``$PIXELVIEW_TESTDATA``), if this checkout has one."""
    root = models_dir()
    return root if root.is_dir() else None


def model_scenes(names=MODEL_FILES) -> list[tuple[str, Scene]]:
    """(file name, Scene) of the real models that are present and load."""
    root = testdata_dir()
    if root is None:
        return []
    out = []
    for name in names:
        path = root / name
        if not path.is_file():
            continue
        try:
            out.append((name, load_scene(path)))
        except PixelviewError:
            continue
    return out
