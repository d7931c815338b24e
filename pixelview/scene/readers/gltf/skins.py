"""glTF skins and a primitive's joint influences (docs/animation.md).

- ``skins[i]``: ``joints`` (node indices, checked), ``inverseBindMatrices`` (MAT4 float; the
  identity for every joint when absent), ``skeleton`` (read, informative only: the joint
  matrices come from the joints' own world transforms).
- ``JOINTS_n`` (unsigned byte / short) and ``WEIGHTS_n`` (float, normalised unsigned byte /
  short), every set the primitive has; the 8 largest influences per vertex are kept.
- Bad data is repaired with a warning, never a NaN: an out-of-range joint index, a NaN or
  negative weight contribute nothing; weights are renormalised to sum 1 (warned when they were
  off by more than 1 %); a vertex left without weight stays in its bind position (joint slot
  ``J``, the bind-space identity); each kind of repair is one warning per mesh, its counts
  added over the mesh's primitives. A skin whose inverse bind matrices do not match its joints
  or are not finite, or that names a node outside the scene, is dropped: its meshes draw
  unskinned in the bind pose, with their node transform.
"""

from __future__ import annotations

import numpy as np

from ...model import Skin, SkinWeights
from .accessors import read_accessor
from .document import Bad, Doc, is_int

#: Most joints one skin may have (the joint texture is 4 x J texels).
MAX_JOINTS = 4096
#: Most influences per vertex the GPU blends (two vec4 sets).
MAX_INFLUENCES = 8
#: A weight sum further than this from 1 is warned about (quantised weights are off by a few
#: 1/255 legitimately); every sum is renormalised.
WEIGHT_SUM_TOLERANCE = 0.01


def read_skins(doc: Doc, nodes: dict) -> list:
    """``Skin`` or None (dropped, warned) per entry of ``skins``."""
    out = []
    for si, s in enumerate(doc.array("skins")):
        try:
            out.append(_skin(doc, si, s, nodes))
        except Bad as e:
            doc.ctx.warn(f"{e}; skin {si} ignored, its meshes drawn in the bind pose")
            out.append(None)
    return out


def _skin(doc: Doc, si: int, s, nodes: dict) -> Skin:
    what = f"skin {si}"
    if not isinstance(s, dict):
        raise Bad(f"{what} is not an object")
    name = s.get("name") if isinstance(s.get("name"), str) else what
    joints = s.get("joints")
    if not isinstance(joints, list) or not joints:
        raise Bad(f"{what}: 'joints' is not a non-empty array")
    if len(joints) > MAX_JOINTS:
        raise Bad(f"{what}: {len(joints)} joints (limit {MAX_JOINTS})")
    for j in joints:
        if not is_int(j):
            raise Bad(f"{what}: joint {j!r} is not a node index")
        if int(j) not in nodes:
            raise Bad(f"{what}: joint node {j!r} is not in the scene")
    joints = [int(j) for j in joints]
    if len(set(joints)) != len(joints):
        raise Bad(f"{what}: a node is listed twice in 'joints'")
    n = len(joints)
    if s.get("inverseBindMatrices") is None:
        ibm = np.tile(np.eye(4), (n, 1, 1))
    else:
        m = read_accessor(doc, s["inverseBindMatrices"], f"{what} inverseBindMatrices",
                          types=("MAT4",), components=(5126,))
        if len(m) != n:
            raise Bad(f"{what}: {len(m)} inverseBindMatrices for {n} joints")
        ibm = m.reshape(n, 4, 4).transpose(0, 2, 1)       # column-major
        if not np.isfinite(ibm).all():
            raise Bad(f"{what}: inverseBindMatrices not finite")
    skel = s.get("skeleton")
    if skel is not None and not (is_int(skel) and int(skel) in nodes):
        doc.ctx.warn(f"{what}: skeleton {skel!r} is not a node in the scene; ignored")
        skel = None
    return Skin(name=name, joints=joints, inverse_bind=ibm,
                skeleton=None if skel is None else int(skel))


def influences(doc: Doc, attrs: dict, n: int, what: str):
    """``(joints n x k int64, weights n x k float64)`` of a primitive's JOINTS_i / WEIGHTS_i
    sets (k = 4 or 8; None when it has none). Raises Bad for a wrong accessor; the values are
    checked per skin by :func:`clean_influences` (warned once per mesh: :class:`Repairs`)."""
    sets = []
    i = 0
    while f"JOINTS_{i}" in attrs and f"WEIGHTS_{i}" in attrs:
        j = read_accessor(doc, attrs[f"JOINTS_{i}"], f"{what} JOINTS_{i}", types=("VEC4",),
                          components=(5121, 5123), normalize=False)
        w = read_accessor(doc, attrs[f"WEIGHTS_{i}"], f"{what} WEIGHTS_{i}", types=("VEC4",),
                          components=(5126, 5121, 5123))
        if len(j) != n or len(w) != n:
            raise Bad(f"{what}: JOINTS_{i}/WEIGHTS_{i} have {len(j)}/{len(w)} elements for "
                      f"{n} vertices")
        sets.append((j, w))
        i += 1
    if not sets:
        return None
    joints = np.concatenate([j for j, _ in sets], axis=1)
    weights = np.concatenate([w for _, w in sets], axis=1)
    return joints, weights


class Repairs:
    """What :func:`clean_influences` repaired, added up over the primitives of one mesh, so each
    kind of repair is one warning per mesh (not one per primitive)."""

    def __init__(self) -> None:
        self.bad = self.over = self.zero = self.off = 0
        self.beyond = -1                      # the largest joint index past the skin's joints
        self.n_joints = 0

    def lines(self) -> list[str]:
        out = []
        if self.bad:
            out.append(f"{self.bad} vertices with NaN or negative weights "
                       "(those influences dropped)")
        if self.beyond >= 0:
            out.append(f"joint index {self.beyond} beyond the skin's {self.n_joints} joints "
                       "(those influences dropped)")
        if self.over:
            out.append(f"more than {MAX_INFLUENCES} influences on {self.over} vertices; the "
                       f"{MAX_INFLUENCES} largest kept")
        if self.zero:
            out.append(f"{self.zero} vertices with all-zero weights stay in the bind pose")
        if self.off:
            out.append(f"weights of {self.off} vertices do not sum to 1; renormalised")
        return out


def clean_mesh_influences(items: list, skin: int, n_joints: int, warn) -> list:
    """The :class:`SkinWeights` of each draw item of one mesh bound to skin ``skin`` (None
    where the item has no influences); ``warn`` gets one line per kind of repair for the whole
    mesh (``mesh 'NAME' (skin S): ...``)."""
    rep = Repairs()
    out = []
    for it in items:
        if it.skin is None:
            out.append(None)
            continue
        j, w = clean_influences(it.skin.joints, it.skin.weights, n_joints, rep)
        out.append(SkinWeights(skin=skin, joints=j, weights=w))
    for line in rep.lines():
        warn(f"mesh '{items[0].name}' (skin {skin}): {line}")
    return out


def clean_influences(joints: np.ndarray, weights: np.ndarray, n_joints: int,
                     rep: Repairs):
    """The influences made usable for a skin of ``n_joints``: ``(joints n x k uint16, weights n x
    k float32)``, k = 4 or 8, weights finite, >= 0, summing to 1; joint ``n_joints`` is the
    bind-space identity slot. ``rep`` counts each kind of repair."""
    joints = np.asarray(joints, np.int64).copy()
    w = np.asarray(weights, np.float64).copy()
    bad_w = ~np.isfinite(w) | (w < 0)
    rep.bad += int(bad_w.any(axis=1).sum())
    w[bad_w] = 0.0
    out = (joints < 0) | (joints >= n_joints)
    if (out & (w > 0)).any():
        rep.beyond = max(rep.beyond, int(joints[out & (w > 0)].max()))
        rep.n_joints = n_joints
    w[out] = 0.0
    joints[out] = 0
    if w.shape[1] > MAX_INFLUENCES:
        order = np.argsort(-w, axis=1, kind="stable")[:, :MAX_INFLUENCES]
        rows = np.arange(len(w))[:, None]
        lost = w.sum(axis=1) - w[rows, order].sum(axis=1)
        rep.over += int((lost > 1e-6).sum())
        joints, w = joints[rows, order], w[rows, order]
    total = w.sum(axis=1)
    zero = total <= 0
    rep.zero += int(zero.sum())
    off = ~zero & (np.abs(total - 1.0) > WEIGHT_SUM_TOLERANCE)
    rep.off += int(off.sum())
    w = np.where(zero[:, None], 0.0, w / np.where(zero, 1.0, total)[:, None])
    w[zero, 0] = 1.0
    joints[zero, 0] = n_joints
    k = 4 if w.shape[1] <= 4 else 8
    if w.shape[1] < k:
        pad = k - w.shape[1]
        w = np.pad(w, ((0, 0), (0, pad)))
        joints = np.pad(joints, ((0, 0), (0, pad)))
    return joints.astype(np.uint16), w.astype(np.float32)
