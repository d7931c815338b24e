"""The scene as the renderer sees it: a flat list of draw items with world transforms.

This is the contract between the loader (``pixelview.scene.readers.load``) and the GPU upload
(``pixelview.passes.scene_gpu``). Everything here is plain numpy, no GL. The classes of a loaded
scene are frozen (issue 25 item 2): rendering and posing never change a loaded scene; a pose is
a new value (``scene.animation.Poser``) and caches live in the objects that use them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Material:
    """A material reduced to what the chain uses.

    ``base_color`` is a linear RGBA factor (glTF baseColorFactor, OBJ Kd + d). ``texture`` is an
    ``H x W x 4`` uint8 array, **sRGB-encoded**, row 0 = the top row of the image file, or None.
    UVs follow the OpenGL/OBJ convention: v = 0 is the *bottom* row of the image (trimesh's
    convention; glTF UVs, whose v = 0 is the top, are flipped by the loader: ``v = 1 - v``, after
    any KHR_texture_transform).
    """

    name: str = "default"
    base_color: tuple = (0.8, 0.8, 0.8, 1.0)
    texture: np.ndarray | None = None
    double_sided: bool = True
    alpha_mode: str = "OPAQUE"  # OPAQUE | MASK | BLEND (BLEND is drawn as OPAQUE)
    alpha_cutoff: float = 0.5


@dataclass(frozen=True)
class DrawItem:
    """One mesh with one material and its world transform.

    ``positions`` (n x 3 float32) are local coordinates *re-centred* on the mesh's bounding-box
    centre; ``transform`` (4 x 4 float64, column vectors: ``world = T @ [p, 1]``) includes that
    offset, so ``T @ positions`` gives true world coordinates even far from the origin.
    ``normals`` (n x 3 float32, unit length or zero) are always present (computed when the file
    has none). ``uvs`` (n x 2 float32) and ``colors`` (n x 4 float32, linear RGBA) are None when
    the mesh lacks them. ``indices`` is m x 3 uint32, every index < n, counter-clockwise front
    faces in local space (a transform with negative determinant flips the winding; the renderer
    handles that, not the loader).
    """

    name: str
    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray
    transform: np.ndarray
    material: Material = field(default_factory=Material)
    uvs: np.ndarray | None = None
    colors: np.ndarray | None = None
    object_id: int = 1
    # for animation: the node the item hangs from, and the item's matrix below that node
    # (``transform = world(node) @ offset``); None for formats without a node hierarchy
    node: int | None = None
    offset: np.ndarray | None = None
    # skinning and morph targets (glTF; docs/animation.md): the vertex data, fixed at load
    skin: "SkinWeights | None" = None
    morph: "MorphTargets | None" = None
    # the pose this item value is in (``scene.animation.Poser.pose`` makes a new item for each
    # pose; the loaded scene's items are the rest pose): joint matrices relative to
    # ``transform`` (J + 1 x 4 x 4 float64, the last one the bind-space identity), morph weights
    # (T,), and the item's world AABB in that pose (the transform alone does not give it once
    # vertices move)
    joint_matrices: np.ndarray | None = None
    morph_weights: np.ndarray | None = None
    posed_bounds: np.ndarray | None = None
    # per-object settings from the model file (glTF extras, MODEL.pixelview.json): checked
    # ObjectParams fields (pixelview/scene/objects.py, docs/objects.md)
    settings: dict = field(default_factory=dict)

    @property
    def deforms(self) -> bool:
        """True when the vertices move relative to each other (skin or morph targets)."""
        return self.skin is not None or self.morph is not None

    @property
    def triangle_count(self) -> int:
        return int(self.indices.shape[0])

    @property
    def mirrored(self) -> bool:
        """True when the transform flips handedness (negative scale): winding must flip."""
        return bool(np.linalg.det(self.transform[:3, :3]) < 0.0)

    def world_bounds(self) -> np.ndarray:
        """2 x 3 float64 world-space AABB of the item's vertices (transform applied; a
        deforming item's bounds in its current pose)."""
        if self.posed_bounds is not None:
            return self.posed_bounds
        lo = self.positions.min(axis=0).astype(np.float64)
        hi = self.positions.max(axis=0).astype(np.float64)
        corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        w = corners @ self.transform.T
        return np.stack([w[:, :3].min(axis=0), w[:, :3].max(axis=0)])


@dataclass(frozen=True)
class SkinWeights:
    """A skinned item's vertex influences: ``joints`` (n x k uint16, k = 4 or 8) index the
    skin's joint list, where index ``J`` (one past the last joint) is the bind-space identity
    (the fallback of a vertex without usable weights); ``weights`` (n x k float32) are finite,
    non-negative and sum to 1 per vertex. ``skin`` indexes ``Scene.skins``."""

    skin: int
    joints: np.ndarray
    weights: np.ndarray

    @property
    def influences(self) -> int:
        return int(self.joints.shape[1])


@dataclass(frozen=True)
class MorphTargets:
    """A mesh's morph targets: ``positions`` (T x n x 3 float32) and ``normals`` (T x n x 3 or
    None) are deltas added with the weights; ``weights`` (T,) float64 are the defaults
    (``node.weights``, else ``mesh.weights``, else zeros)."""

    positions: np.ndarray
    normals: np.ndarray | None
    weights: np.ndarray

    @property
    def count(self) -> int:
        return int(self.positions.shape[0])


@dataclass(frozen=True)
class Skin:
    """A glTF skin: ``joints`` (node indices), ``inverse_bind`` (J x 4 x 4 float64; identity
    when the file has none), ``skeleton`` (the common root node, informative)."""

    name: str
    joints: list
    inverse_bind: np.ndarray
    skeleton: int | None = None


@dataclass(frozen=True)
class Node:
    """A glTF node, kept for re-posing: its parent and its local transform, as a matrix (not
    animatable, per the glTF spec) or as translation / rotation (quaternion x, y, z, w) /
    scale."""

    parent: int | None
    matrix: np.ndarray | None = None
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    scale: np.ndarray = field(default_factory=lambda: np.ones(3))
    weights: np.ndarray | None = None      # morph weights overriding mesh.weights


@dataclass(frozen=True)
class AnimationChannel:
    """One animated property of one node: ``path`` is translation, rotation, scale or weights
    (k = the node's morph target count); ``times`` (n,) ascending seconds; ``values`` (n, k), or
    (n, 3, k) for CUBICSPLINE (in-tangent, value, out-tangent); ``interpolation`` LINEAR, STEP
    or CUBICSPLINE."""

    node: int
    path: str
    times: np.ndarray
    values: np.ndarray
    interpolation: str = "LINEAR"


@dataclass(frozen=True)
class Animation:
    name: str
    channels: list
    duration: float


@dataclass
class ReadResult:
    """What a reader returns to ``load_scene``: the draw items and, for glTF, the node tree,
    the animations and the skins."""

    items: list
    nodes: dict = field(default_factory=dict)
    node_order: list = field(default_factory=list)
    animations: list = field(default_factory=list)
    skins: list = field(default_factory=list)


@dataclass(frozen=True)
class Scene:
    """What a model file became. ``warnings`` lists what was dropped or repaired, one line each
    (missing texture, NaN vertices dropped, ...); the viewer and the CLI show them."""

    items: list
    source: str = ""
    warnings: list = field(default_factory=list)
    # glTF node animation, skins and morph targets (docs/animation.md)
    nodes: dict = field(default_factory=dict)          # node index -> Node
    node_order: list = field(default_factory=list)     # parents before children
    animations: list = field(default_factory=list)     # Animation
    # the files the model was read from: the model file first, then every file it referenced
    # (buffers, textures, .mtl), found or not, as real paths (the viewer's watch follows them)
    files: list = field(default_factory=list)
    # problems that are errors but leave the model usable (a side file that is not JSON)
    errors: list = field(default_factory=list)
    skins: list = field(default_factory=list)          # Skin

    @property
    def triangle_count(self) -> int:
        return sum(i.triangle_count for i in self.items)

    @property
    def vertex_count(self) -> int:
        return sum(int(i.positions.shape[0]) for i in self.items)

    def bounds(self) -> np.ndarray:
        """2 x 3 float64 world AABB of all items. A scene with no items has unit bounds."""
        if not self.items:
            return np.array([[-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]])
        b = np.array([i.world_bounds() for i in self.items])
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])

    def center_radius(self) -> tuple[np.ndarray, float]:
        """Bounding-sphere centre (float64) and radius (> 0 even for a flat or point scene)."""
        return bounding_sphere(self.bounds())


def bounding_sphere(b: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and radius (> 0 even for a flat or point box) of the sphere around AABB ``b``."""
    c = 0.5 * (b[0] + b[1])
    r = 0.5 * float(np.linalg.norm(b[1] - b[0]))
    if not np.isfinite(r) or r <= 0.0:
        r = max(1e-30, float(np.abs(c).max()) * 1e-7, 1e-12)
    return c, r
