"""Generate ``assets/default_scene.glb``, the scene pixelview opens when no model is given.

    python assets/make_default_scene.py            # writes assets/default_scene.glb

Deterministic (seeded). What it holds, and why (the chain needs to be shown off):

- a tiled ground slab with a procedurally generated tile texture (flat surface, texture, sharp
  slab edges);
- Spot the cow (Keenan Crane, CC0; ``spot.obj``) with procedural black-and-white patches as
  ``COLOR_0`` vertex colours (a curved organic surface, vertex colours);
- a sphere, a torus, a cube, a cylinder and a cone in distinct colours (smooth, mixed and sharp
  edges, silhouettes of every kind).

Every object is its own node with a translation / rotation / scale, so the file also exercises
the node transforms. Normals are written (computed with pixelview's crease splitting), colours
are linear floats, the texture is an embedded PNG. Everything here is generated, hence CC0; see
``assets/ATTRIBUTION.md``.
"""

from __future__ import annotations

import io
import json
import struct
import sys
from pathlib import Path

import numpy as np
import trimesh
from PIL import Image

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from pixelview.scene.mesh import crease_normals  # noqa: E402

SPOT = HERE / "spot.obj"
OUT = HERE / "default_scene.glb"
RNG = np.random.default_rng(20230417)


# -- geometry -------------------------------------------------------------------------------

def with_normals(vertices, faces, uvs=None):
    src, normals, faces = crease_normals(np.asarray(vertices, float), np.asarray(faces),
                                         keep_vertices=uvs is not None)
    out = {"positions": np.asarray(vertices, float)[src], "normals": normals, "faces": faces}
    if uvs is not None:
        out["uvs"] = np.asarray(uvs, float)[src]
    return out


def ground_slab(size=8.0, thickness=0.25):
    """A slab whose top is y = 0: top face textured over UV 0..1, sides textured in strips."""
    h = size / 2
    quads = []  # (4 corners ccw seen from outside, 4 uvs)
    top = [(-h, 0, h), (h, 0, h), (h, 0, -h), (-h, 0, -h)]
    quads.append((top, [(0, 0), (1, 0), (1, 1), (0, 1)]))
    y0, y1 = -thickness, 0.0
    t = thickness / size
    sides = [
        [(-h, y0, h), (h, y0, h), (h, y1, h), (-h, y1, h)],      # +z
        [(h, y0, -h), (-h, y0, -h), (-h, y1, -h), (h, y1, -h)],  # -z
        [(h, y0, h), (h, y0, -h), (h, y1, -h), (h, y1, h)],      # +x
        [(-h, y0, -h), (-h, y0, h), (-h, y1, h), (-h, y1, -h)],  # -x
    ]
    for s in sides:
        quads.append((s, [(0, 0), (1, 0), (1, t), (0, t)]))
    bottom = [(-h, y0, -h), (h, y0, -h), (h, y0, h), (-h, y0, h)]
    quads.append((bottom, [(0, 0), (1, 0), (1, 1), (0, 1)]))
    pos, uv, faces = [], [], []
    for corners, uvs in quads:
        b = len(pos)
        pos += corners
        uv += uvs
        faces += [(b, b + 1, b + 2), (b, b + 2, b + 3)]
    return with_normals(pos, faces, uv)


def tile_texture(n_tiles=8, px=64):
    """Stone tiles with grout and a little per-tile colour variation (sRGB PNG bytes)."""
    size = n_tiles * px
    y, x = np.mgrid[0:size, 0:size]
    tx, ty = x // px, y // px
    base = np.array([[0.60, 0.55, 0.47], [0.50, 0.47, 0.42]])[(tx + ty) % 2]
    jitter = RNG.uniform(-0.05, 0.05, (n_tiles, n_tiles, 1))
    col = base + jitter[ty, tx]
    noise = RNG.uniform(-0.025, 0.025, (size, size, 1))
    col = col + noise
    lx, ly = x % px, y % px
    grout = (lx < 3) | (ly < 3)
    col[grout] = [0.28, 0.26, 0.24]
    img = (np.clip(col, 0, 1) * 255 + 0.5).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(img, "RGB").save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def spot_with_patches():
    """Spot with cow patches: vertices near one of a few random surface points are dark."""
    m = trimesh.load(SPOT, process=False, force="mesh")
    v = np.asarray(m.vertices, float)
    g = with_normals(v, m.faces)
    p = g["positions"]
    centres = p[RNG.choice(len(p), 11, replace=False)]
    radii = RNG.uniform(0.14, 0.26, len(centres))
    d = np.linalg.norm(p[:, None, :] - centres[None], axis=2) / radii[None]
    dark = (d < 1.0).any(axis=1)
    white, black = np.array([0.80, 0.78, 0.74, 1.0]), np.array([0.02, 0.02, 0.02, 1.0])
    g["colors"] = np.where(dark[:, None], black, white)
    # muzzle: the front-most vertices (Spot looks down -z) get a pink nose (linear colour)
    front = p[:, 2] < p[:, 2].min() + 0.10
    g["colors"][front] = [0.75, 0.33, 0.35, 1.0]
    return g, float(-v[:, 1].min())


def primitive_meshes():
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.6)
    torus = trimesh.creation.torus(major_radius=0.55, minor_radius=0.2, major_sections=48,
                                   minor_sections=24)
    cube = trimesh.creation.box(extents=(0.9, 0.9, 0.9))
    cyl = trimesh.creation.cylinder(radius=0.35, height=1.4, sections=40)
    cone = trimesh.creation.cone(radius=0.45, height=1.1, sections=40)
    return {k: with_normals(m.vertices, m.faces)
            for k, m in (("sphere", sphere), ("torus", torus), ("cube", cube),
                         ("cylinder", cyl), ("cone", cone))}


# -- glTF writing ---------------------------------------------------------------------------

class GLB:
    def __init__(self):
        self.bin = bytearray()
        self.tree = {"asset": {"version": "2.0", "generator": "pixelview make_default_scene.py",
                               "copyright": "CC0 (generated); Spot by Keenan Crane, CC0"},
                     "scene": 0, "scenes": [{"name": "default", "nodes": []}], "nodes": [],
                     "meshes": [], "materials": [], "accessors": [], "bufferViews": [],
                     "buffers": []}

    def view(self, data: bytes, target=None) -> int:
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.tree["bufferViews"].append(v)
        return len(self.tree["bufferViews"]) - 1

    def accessor(self, arr, kind):
        if kind == "indices":
            a = np.ascontiguousarray(arr, dtype="<u4").ravel()
            acc = {"componentType": 5125, "type": "SCALAR", "count": int(a.size),
                   "bufferView": self.view(a.tobytes(), 34963)}
        else:
            a = np.ascontiguousarray(arr, dtype="<f4")
            acc = {"componentType": 5126, "type": f"VEC{a.shape[1]}", "count": int(a.shape[0]),
                   "bufferView": self.view(a.tobytes(), 34962)}
            if kind == "POSITION":
                acc["min"] = a.min(axis=0).tolist()
                acc["max"] = a.max(axis=0).tolist()
        self.tree["accessors"].append(acc)
        return len(self.tree["accessors"]) - 1

    def material(self, name, color, texture=None):
        m = {"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": [float(c) for c in color], "metallicFactor": 0.0,
            "roughnessFactor": 0.8}}
        if texture is not None:
            m["pbrMetallicRoughness"]["baseColorTexture"] = {"index": texture}
        self.tree["materials"].append(m)
        return len(self.tree["materials"]) - 1

    def texture(self, png: bytes) -> int:
        self.tree.setdefault("images", []).append(
            {"bufferView": self.view(png), "mimeType": "image/png"})
        self.tree.setdefault("samplers", []).append(
            {"magFilter": 9728, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497})
        self.tree.setdefault("textures", []).append(
            {"sampler": len(self.tree["samplers"]) - 1, "source": len(self.tree["images"]) - 1})
        return len(self.tree["textures"]) - 1

    def node(self, name, g, material, translation=(0, 0, 0), rotation=(0, 0, 0, 1),
             scale=(1, 1, 1)):
        attrs = {"POSITION": self.accessor(g["positions"], "POSITION"),
                 "NORMAL": self.accessor(g["normals"], "NORMAL")}
        if "uvs" in g:
            uv = np.asarray(g["uvs"], float).copy()
            uv[:, 1] = 1.0 - uv[:, 1]  # OpenGL v-up -> glTF v-down
            attrs["TEXCOORD_0"] = self.accessor(uv, "TEXCOORD_0")
        if "colors" in g:
            attrs["COLOR_0"] = self.accessor(g["colors"], "COLOR_0")
        prim = {"attributes": attrs, "indices": self.accessor(g["faces"], "indices"),
                "material": material, "mode": 4}
        self.tree["meshes"].append({"name": name, "primitives": [prim]})
        node = {"name": name, "mesh": len(self.tree["meshes"]) - 1,
                "translation": [float(t) for t in translation],
                "rotation": [float(r) for r in rotation], "scale": [float(s) for s in scale]}
        self.tree["nodes"].append(node)
        self.tree["scenes"][0]["nodes"].append(len(self.tree["nodes"]) - 1)

    def write(self, path: Path):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.tree["buffers"] = [{"byteLength": len(self.bin)}]
        js = json.dumps(self.tree, separators=(",", ":")).encode("utf-8")
        js += b" " * (-len(js) % 4)
        total = 12 + 8 + len(js) + 8 + len(self.bin)
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, total))
            f.write(struct.pack("<II", len(js), 0x4E4F534A) + js)
            f.write(struct.pack("<II", len(self.bin), 0x004E4942) + bytes(self.bin))


def yaw(deg):
    a = np.radians(deg) / 2
    return (0.0, float(np.sin(a)), 0.0, float(np.cos(a)))


def main():
    glb = GLB()
    tex = glb.texture(tile_texture())
    glb.node("ground", ground_slab(), glb.material("tiles", (1, 1, 1, 1), tex))
    cow, feet = spot_with_patches()
    s = 1.5
    glb.node("spot", cow, glb.material("cow", (1, 1, 1, 1)), translation=(-0.3, feet * s, 0.3),
             rotation=yaw(200), scale=(s, s, s))
    prims = primitive_meshes()
    glb.node("sphere", prims["sphere"], glb.material("red", (0.80, 0.08, 0.06, 1)),
             translation=(2.1, 0.6, -0.9))
    glb.node("torus", prims["torus"], glb.material("teal", (0.03, 0.45, 0.40, 1)),
             translation=(-2.3, 0.2, 1.6), rotation=(-0.7071068, 0, 0, 0.7071068))
    glb.node("cube", prims["cube"], glb.material("yellow", (0.90, 0.60, 0.04, 1)),
             translation=(1.9, 0.45, 1.7), rotation=yaw(30))
    glb.node("cylinder", prims["cylinder"], glb.material("blue", (0.06, 0.18, 0.75, 1)),
             translation=(-2.2, 0.7, -1.6), rotation=(-0.7071068, 0, 0, 0.7071068))
    glb.node("cone", prims["cone"], glb.material("purple", (0.45, 0.10, 0.60, 1)),
             translation=(0.3, 0.0, -2.4), rotation=(-0.7071068, 0, 0, 0.7071068))
    glb.write(OUT)
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
