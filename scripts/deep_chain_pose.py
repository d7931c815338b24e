"""Posing cost in a deep node chain (issue 23 item 3; docs/robustness.md, "Deep chain"): a skinned
bar (tests/test_skinning.py) below a chain of DEPTH plain nodes, written to a temporary folder;
prints the world-matrix time per clip time and one clip_bounds. Run from outside the repository
to time another checkout's code (PYTHONPATH=THAT_CHECKOUT; in the repository root, cwd's
pixelview wins):

    .venv/bin/python scripts/deep_chain_pose.py [DEPTH]
"""

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(1, str(ROOT / "tests"))


def chain_file(depth: int, folder: Path) -> Path:
    from test_skinning import bar

    def edit(tree):
        n0 = len(tree["nodes"])
        roots = tree["scenes"][0]["nodes"]
        roots.remove(0)
        for k in range(depth):
            tree["nodes"].append({"name": f"c{k}", "translation": [0.0001, 0, 0],
                                  "children": [n0 + k + 1] if k < depth - 1 else [0]})
        roots.append(n0)
    return bar(folder, edit=edit, name=f"chain{depth}.glb")


def main() -> None:
    from pixelview.scene import animation as A
    from pixelview.scene.readers.limits import LoadLimits
    from pixelview.scene.readers.load import load_scene

    depth = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    with tempfile.TemporaryDirectory() as tmp:
        s = load_scene(chain_file(depth, Path(tmp)), LoadLimits(node_depth=depth + 10))
    anim = s.animations[0]
    tab = A.Poser(s).tables
    tab.world(anim, 0.0)
    t0 = time.perf_counter()
    for t in np.linspace(0, anim.duration, 20):
        tab.world(anim, float(t))
    w = (time.perf_counter() - t0) / 20
    t0 = time.perf_counter()
    A.clip_bounds(s, anim)
    cb = time.perf_counter() - t0
    print(f"{A.__file__}: {len(s.node_order)} nodes: world {w * 1e3:.2f} ms per time, "
          f"clip_bounds {cb:.3f} s ({len(A.sample_times(anim))} times)")


if __name__ == "__main__":
    main()
