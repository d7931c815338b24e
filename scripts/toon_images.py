"""Regenerates docs/images/toon_rim.png (docs/toon.md): the paper's lighting, toon bands, the rim
light and both, side by side, on the bundled scene and on the cow. Run from the repository root:

    .venv/bin/python scripts/toon_images.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "images"

#: (label, lighting changes): the columns of the picture
LOOKS = (("paper lighting", {}),
         ("toon: 3 bands", {"toon_bands": 3, "toon_softness": 0.02}),
         ("rim light", {"rim": 2.0, "rim_power": 6.0, "rim_color": (0.55, 0.8, 1.0)}),
         ("3 bands + rim", {"toon_bands": 3, "toon_softness": 0.02, "rim": 2.0,
                            "rim_power": 6.0, "rim_color": (0.55, 0.8, 1.0)}))


def main() -> int:
    from pixelview.testing.pictures import label
    from pixelview.params import ChainParams
    from pixelview.chain.pipeline import headless_pipeline
    from pixelview.scene.default import load_default_scene
    from pixelview.scene.readers.load import load_scene

    OUT.mkdir(parents=True, exist_ok=True)
    rows = []
    with headless_pipeline(load_default_scene()) as pipe:
        for scene, camera in ((None, {"distance": 0.8}),
                              (load_scene(ROOT / "assets" / "spot.obj"), {"yaw": 120, "pitch": 10})):
            if scene is not None:
                pipe.set_scene(scene)
            base = ChainParams().set("output", size=(400, 300)).set("camera", **camera)
            rows.append(np.concatenate(
                [label(pipe.render(base.set("lighting", **kw)).final_rgba8()[..., :3], text)
                 for text, kw in LOOKS], axis=1))
    img = np.concatenate(rows, axis=0)
    Image.fromarray(img).save(OUT / "toon_rim.png")
    print(OUT / "toon_rim.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
