"""Regenerates docs/images/objects.png (docs/objects.md): the bundled scene as the chain draws
it, and with per-object settings (the cow: a red outline; the sphere: no outline, no dither,
3 toon bands; the torus: no edges; the ground: the gameboy palette). Run from the repository
root:

    .venv/bin/python scripts/objects_image.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "images"

SETTINGS = {"spot": {"outline_color": (0.9, 0.1, 0.1)},
            "sphere": {"outline": False, "dither": False, "toon_bands": 3},
            "torus": {"edges": False},
            "ground": {"palette": "gameboy"}}


def main() -> int:
    from pixelview.testing.pictures import label
    from pixelview.params import ChainParams
    from pixelview.params_objects import ObjectParams
    from pixelview.chain.pipeline import headless_pipeline
    from pixelview.scene.default import load_default_scene

    base = ChainParams().set("output", size=(480, 300)).set("camera", distance=0.8)
    p = base
    for name, kw in SETTINGS.items():
        p = p.set_object(name, ObjectParams(**kw))
    with headless_pipeline(load_default_scene()) as pipe:
        row = [label(pipe.render(q).final_rgba8()[..., :3], t)
               for t, q in (("the chain", base), ("per-object settings", p))]
    img = np.concatenate(row, axis=1)
    Image.fromarray(img).resize((img.shape[1] * 2, img.shape[0] * 2), Image.NEAREST).save(
        OUT / "objects.png")
    print(OUT / "objects.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
