"""Regenerates docs/images/walk_cycle.png (docs/animation.md): the lumberjack's Walk at 12 fps,
4 directions, in place, one row per direction (the sheet's columns and rows transposed for the
page), on a light background, upscaled 3x. Run from the repository root:

    .venv/bin/python scripts/animation_images.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from pixelview.testing.testdata import models_dir

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "images"
MODEL = models_dir() / "animated" / "lumberjack" / "lumberjack.glb"


def main() -> int:
    from pixelview.sprites import render as sprites
    from pixelview.params import ChainParams
    from pixelview.chain.pipeline import headless_pipeline
    from pixelview.scene.readers.load import load_scene

    scene = load_scene(MODEL)
    p = (ChainParams().set("pixelate", pixel_size=3).apply(sprites.SPRITE_DEFAULTS)
         .set("sprites", directions=4, sprite_size=44, clips="Walk", fps=12.0, in_place=True)
         .set("camera", pitch=20.0))
    with headless_pipeline(scene) as pipe:
        sheet = sprites.render_sheet(pipe, p, name="lumberjack")
    S = p.sprites.sprite_size
    img = sheet.image
    frames, dirs = img.shape[0] // S, img.shape[1] // S
    cells = img.reshape(frames, S, dirs, S, 4).transpose(2, 1, 0, 3, 4).reshape(
        dirs * S, frames * S, 4)
    bg = np.zeros_like(cells)
    bg[..., :3] = 225
    bg[..., 3] = 255
    a = cells[..., 3:4].astype(np.float64) / 255.0
    out = (cells[..., :3] * a + bg[..., :3] * (1 - a)).astype(np.uint8)
    out = np.repeat(np.repeat(out, 3, axis=0), 3, axis=1)
    OUT.mkdir(parents=True, exist_ok=True)
    Image.fromarray(out).save(OUT / "walk_cycle.png")
    print(OUT / "walk_cycle.png", out.shape)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
