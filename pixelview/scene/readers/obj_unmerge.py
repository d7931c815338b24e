"""The vertices of an OBJ mesh unmerged where their UVs or normals differ, as trimesh's
``load_obj`` does it (one mesh, or one material group, at a time): :func:`with_attributes`
takes its parsed arrays on; :func:`unmerge_faces` is trimesh's ``unmerge_faces`` with its
``np.unique`` (about 7x its input's memory in numpy 2.4) done as the stable sort it is."""

from __future__ import annotations

import numpy as np


def with_attributes(v, vt, vn, vc, faces, faces_tex, faces_norm, material=None) -> dict:
    """trimesh's ``load_obj`` from its parsed arrays on, for one mesh (``material``: its
    trimesh material, or None): vertices unmerged where their UVs or normals differ
    (:func:`unmerge_faces`), vertex colours ``vc`` taken along."""
    vt = None if vt is None else vt[:, :2]
    if faces_tex is not None:
        if faces_norm is not None and len(faces_norm) == len(faces):
            new_faces, mask_v, mask_vt, mask_vn = unmerge_faces(faces, faces_tex, faces_norm)
        else:
            mask_vn = None
            new_faces, mask_v, mask_vt = unmerge_faces(faces, faces_tex)
        uv = vt[mask_vt]
    else:
        uv = None
        if vn is not None and np.shape(faces_norm) == faces.shape:
            new_faces, mask_v, mask_vn = unmerge_faces(faces, faces_norm)
        else:
            mask_v = np.zeros(len(v), dtype=bool)
            mask_v[faces] = True
            inverse = np.zeros(len(v), dtype=np.int64)
            inverse[mask_v] = np.arange(mask_v.sum())
            new_faces = inverse[faces]
            mask_vn = None
    g = {"vertices": v[mask_v].copy(), "faces": new_faces}
    if vc is not None:
        g["vertex_colors"] = vc[mask_v]
    if mask_vn is not None:
        normals = vn[mask_vn]
        if normals.shape == g["vertices"].shape:
            g["vertex_normals"] = normals
    g["visual"] = visual(uv, material, len(g["vertices"]))
    return g


def visual(uv, material, n: int):
    """The ``visual`` trimesh's ``load_obj`` gives a mesh of ``n`` vertices."""
    from trimesh.visual.texture import TextureVisuals  # heavy: trimesh

    if material is not None:
        return TextureVisuals(uv=uv, material=material)
    return TextureVisuals(uv=uv) if uv is not None and len(uv) == n else None


def unmerge_faces(faces, *args):
    """``trimesh.visual.texture.unmerge_faces(faces, *args)`` (``maintain_faces=False``), the
    same steps and results, but its ``np.unique`` (about 7x its input's memory in numpy 2.4)
    done as the stable sort it is: the (vertex, UV, normal) index rows hashed by trimesh's
    ``hashable_rows``, unique rows at their first occurrence in hash order, the vertex order
    by the same ``argsort``."""
    from trimesh.grouping import hashable_rows  # heavy: trimesh

    stack = np.column_stack([np.asanyarray(faces).reshape(-1)]
                            + [np.asanyarray(a).reshape(-1) for a in args])
    rows = hashable_rows(stack)
    perm = np.argsort(rows, kind="mergesort")      # what np.unique uses for return_index
    srt = rows[perm]
    del rows
    new = np.empty(srt.shape, dtype=bool)
    new[:1] = True
    if srt.dtype.kind == "V":
        new[1:] = srt[1:] != srt[:-1]
    else:
        np.not_equal(srt[1:], srt[:-1], out=new[1:])
    del srt
    unique = perm[new]
    inverse = np.empty(perm.shape, dtype=np.intp)
    inverse[perm] = np.cumsum(new) - 1
    del perm, new
    pairs = stack[unique]
    del stack, unique
    order = pairs[:, 0].argsort()
    pairs = pairs[order]
    remap = np.zeros(len(order), dtype=np.int64)
    remap[order] = np.arange(len(order))
    new_faces = remap[inverse].reshape((-1, faces.shape[1]))
    return [new_faces, *pairs.T]
