"""What the binary and the ASCII PLY readers share (``ply_binary.py``, ``ply_ascii.py``): the
vertex properties trimesh reads as UVs and colours, and the UVs it makes of them."""

from __future__ import annotations

import numpy as np
from ..normals import blocks

#: vertex property pairs trimesh reads as texture coordinates, in its order of preference
UV_PAIRS = (("texture_u", "texture_v"), ("u", "v"), ("s", "t"))
#: the vertex colour properties, in channel order
COLORS = ("red", "green", "blue", "alpha")


def uvs(n: int, faces, texcoord, columns):
    """The n x 2 UVs trimesh's ``load_ply`` (``fix_texture=False``) gives: zeros, then each
    face corner's coordinates written at its vertex, from the face's ``texcoord`` list or the
    vertex's (u, v) properties, in face order, a block of faces at a time. None when a face
    index is out of range (trimesh raises there: its path says so)."""
    m = len(faces)
    if m and (int(faces.min()) < 0 or int(faces.max()) >= n):
        return None
    out = np.zeros((n, 2))
    for s, e in blocks(m):
        fr = faces[s:e].reshape(-1)
        if texcoord is not None:
            out[fr] = texcoord[s:e].reshape((-1, 2))
        else:
            out[fr] = np.stack((columns[0][fr], columns[1][fr]), axis=-1)
    return out
