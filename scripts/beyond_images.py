"""Regenerates the pictures of docs/beyond.md (issue 6): Canny against geometry outlines, the
dither anchors and a sprite sheet. Run from the repository root:

    .venv/bin/python scripts/beyond_images.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from pixelview.testing.pictures import label

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "images"


def main() -> int:
    from pixelview.params import ChainParams
    from pixelview.chain.pipeline import headless_pipeline
    from pixelview.scene.default import load_default_scene
    from pixelview.scene.readers.load import load_scene
    from pixelview.sprites import render as sprites

    OUT.mkdir(parents=True, exist_ok=True)
    with headless_pipeline(load_default_scene()) as pipe:
        base = ChainParams().set("output", size=(480, 300)).set("camera", distance=0.8)
        shots = [("Canny outlines (the paper)", base),
                 ("geometry outlines, 1 block", base.set("edge", source="none")
                  .set("pixelate", geometry_outline=True)),
                 ("geometry + convex highlights", base.set("edge", source="none")
                  .set("pixelate", geometry_outline=True, highlight=0.45))]
        row = [label(pipe.render(p).final_rgba8()[..., :3], t) for t, p in shots]
        img = np.concatenate(row, axis=1)
        Image.fromarray(img).resize((img.shape[1] * 2, img.shape[0] * 2), Image.NEAREST).save(
            OUT / "outlines_canny_vs_geometry.png")
        anchors = [(f"anchor: {a}", base.set("dither", anchor=a, palette="pico8")
                    .set("camera", projection="orthographic", snap=True, distance=0.45, yaw=25,
                         pitch=30)
                    .set("edge", source="none").set("pixelate", geometry_outline=True))
                   for a in ("screen", "surface")]
        row = [label(pipe.render(p).final_rgba8()[..., :3], t) for t, p in anchors]
        img = np.concatenate(row, axis=1)
        Image.fromarray(img).resize((img.shape[1] * 2, img.shape[0] * 2), Image.NEAREST).save(
            OUT / "dither_anchors.png")
        # a sprite sheet: the bundled cow, 8 directions, 2 pitches, an automatic palette
        spot = load_scene(ROOT / "assets" / "spot.obj")
        pipe.set_scene(spot)
        p = ChainParams()
        for stage, kv in sprites.SPRITE_DEFAULTS.items():
            p = p.set(stage, **kv)
        p = p.set("sprites", directions=8, pitches="20,50", sprite_size=48) \
            .set("dither", palette="pico8").set("pixelate", geometry_outline=True, highlight=0.4) \
            .set("edge", source="none")
        sheet = sprites.render_sheet(pipe, p, "spot")
        a = Image.fromarray(sheet.image)
        bg = Image.new("RGBA", a.size, (88, 92, 112, 255))
        bg.alpha_composite(a)
        bg = bg.resize((a.width * 2, a.height * 2), Image.NEAREST)
        bg.save(OUT / "sprites_spot.png")
    print("wrote", *(OUT / n for n in ("outlines_canny_vs_geometry.png", "dither_anchors.png",
                                       "sprites_spot.png")))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
