"""Scenes built in code for the GPU tests (the loader's own tests use real files)."""

from __future__ import annotations

import numpy as np
import trimesh

from pixelview.scene.model import DrawItem, Material, Scene


def item_from_mesh(mesh: trimesh.Trimesh, color, object_id: int, transform=None,
                   smooth: bool = True, texture=None, uvs=None, double_sided=True) -> DrawItem:
    """A DrawItem from a trimesh mesh, re-centred as the loader does."""
    if not smooth:
        mesh = mesh.copy()
        mesh.unmerge_vertices()
    c = mesh.bounds.mean(axis=0)
    T = (np.eye(4) if transform is None else np.asarray(transform, np.float64))
    T = T @ trimesh.transformations.translation_matrix(c)
    return DrawItem(name=f"item{object_id}", positions=(mesh.vertices - c).astype(np.float32),
                    normals=np.asarray(mesh.vertex_normals, np.float32),
                    indices=np.asarray(mesh.faces, np.uint32), transform=T,
                    material=Material(base_color=tuple(color) + (1.0,), texture=texture,
                                      double_sided=double_sided),
                    uvs=uvs, object_id=object_id)


def primitive_scene(scale: float = 1.0, offset=(0.0, 0.0, 0.0)) -> Scene:
    """A sphere, a box, a torus and a ground slab; ``scale`` and ``offset`` move it all."""
    S = trimesh.transformations.scale_matrix(scale)
    T = trimesh.transformations.translation_matrix(offset) @ S
    parts = []
    s = trimesh.creation.icosphere(3, 0.6)
    s.apply_translation([-0.8, 0.6, 0])
    parts.append(item_from_mesh(s, (0.8, 0.2, 0.15), 1, T))
    b = trimesh.creation.box((0.9, 0.9, 0.9))
    b.apply_translation([0.7, 0.45, 0.3])
    parts.append(item_from_mesh(b, (0.2, 0.5, 0.85), 2, T, smooth=False))
    t = trimesh.creation.torus(0.45, 0.15, major_sections=48, minor_sections=16)
    t.apply_translation([0.1, 0.3, -0.9])
    parts.append(item_from_mesh(t, (0.9, 0.75, 0.2), 3, T))
    g = trimesh.creation.box((4, 0.1, 4))
    g.apply_translation([0, -0.05, 0])
    parts.append(item_from_mesh(g, (0.35, 0.6, 0.3), 4, T, smooth=False))
    return Scene(items=parts, source="primitives")
