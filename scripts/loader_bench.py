"""Load-time and peak-memory numbers of ``load_scene`` for docs/robustness.md.

    python scripts/loader_bench.py [--corpus DIR]

Writes the 1.6M-triangle test grid (1000 x 800 quads, as in
tests/test_loader_hardening.py::test_big_mesh_1_6m_triangles) as GLB, binary PLY, binary STL and
OBJ into a temporary folder, then loads each file, and the large corpus files, in a fresh process
(peak RSS is that process's VmHWM, interpreter and imports included; the baseline in
parentheses is the peak before load_scene). Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from pixelview.testing.testdata import models_dir

ROOT = Path(__file__).resolve().parent.parent

CHILD = """
import sys, time
sys.path.insert(0, {root!r})
import numpy, trimesh, PIL.Image, scipy.sparse.csgraph  # imports are not the loader's time
from pixelview.scene.readers.load import load_scene

def hwm():  # peak resident set of this process (ru_maxrss would include the forking parent)
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024

rss0 = hwm()
t = time.perf_counter()
s = load_scene({path!r})
dt = time.perf_counter() - t
print(s.triangle_count, s.vertex_count, dt, rss0, hwm())
"""


def grid_files(folder: Path) -> list:
    import trimesh

    sys.path.insert(0, str(ROOT / "tests"))
    from loader_util import GltfBuilder, wavy_grid

    v, f = wavy_grid(1001, 801)
    g = GltfBuilder()
    g.node(g.mesh(v, f))
    out = [g.write_glb(folder / "grid_1.6M.glb")]
    m = trimesh.Trimesh(v, f, process=False)
    for ext in ("ply", "stl"):
        p = folder / f"grid_1.6M.{ext}"
        m.export(p)
        out.append(p)
    p = folder / "grid_1.6M.obj"
    p.write_text(trimesh.exchange.obj.export_obj(m, include_normals=False,
                                                 include_texture=False))
    out.append(p)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--corpus", default=models_dir())
    args = ap.parse_args()
    corpus = Path(args.corpus)
    with tempfile.TemporaryDirectory() as tmp:
        files = grid_files(Path(tmp))
        files += [corpus / n for n in ("SheenCloth.glb", "igea.ply", "CesiumMilkTruck.glb",
                                       "ClearCoatTest/ClearCoatTest.gltf", "mode5.gltf")
                  if (corpus / n).exists()]
        files.append(ROOT / "assets" / "default_scene.glb")
        print("| file | size | triangles | vertices | load time | peak RSS (baseline) |")
        print("|---|---|---|---|---|---|")
        for p in files:
            r = subprocess.run([sys.executable, "-c", CHILD.format(root=str(ROOT),
                                                                   path=str(p))],
                               capture_output=True, text=True, timeout=600)
            if r.returncode:
                print(f"| {p.name} | failed: {r.stderr.strip().splitlines()[-1]} |")
                continue
            tris, verts, dt, rss0, rss = r.stdout.split()
            print(f"| `{p.name}` | {p.stat().st_size / 2**20:.1f} MB | {int(tris):,} | "
                  f"{int(verts):,} | {float(dt):.2f} s | {float(rss):.0f} MB "
                  f"({float(rss0):.0f} MB) |")


if __name__ == "__main__":
    main()
