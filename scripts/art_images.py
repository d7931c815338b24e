"""Regenerates the pictures of docs/lines.md (issue 20): the same sheet frames of an animated
character in each shipped style at 1x and 4x side by side (``styles_sheet.png``), and the hue
shift off and on (``hue_shift.png``). Run from the repository root:

    .venv/bin/python scripts/art_images.py [MODEL]

(default MODEL: the shared lumberjack, ../shared/testdata/models/animated/lumberjack).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "images"
#: the frames shown: (direction, frame) of the first clip
CELLS = ((0, 0), (1, 2), (2, 4), (3, 6))
DIRECTIONS, SIZE, PIXEL = 8, 64, 2


def _model() -> Path:
    if len(sys.argv) > 1:
        return Path(sys.argv[1])
    from pixelview.bench.scenes import testdata_dir
    return testdata_dir() / "animated" / "lumberjack" / "lumberjack.glb"


def _frames(pipe, params) -> list[np.ndarray]:
    from pixelview.sprites.render import render_sheet

    sheet = render_sheet(pipe, params, "art", want_buffers=False)
    by_view = {}
    for fr in sheet.frames:
        v = fr.view
        by_view.setdefault((v.direction, v.clip_frame), fr)
    out = []
    for cell in CELLS:
        x, y, w, h = by_view[cell].rect
        out.append(sheet.image[y:y + h, x:x + w])
    return out


def _on(bg, rgba) -> np.ndarray:
    a = rgba[..., 3:4] / 255.0
    return (rgba[..., :3] * a + np.asarray(bg) * (1 - a)).astype(np.uint8)


def _row(frames, bg=(236, 232, 224)) -> np.ndarray:
    small = np.concatenate([_on(bg, f) for f in frames], axis=1)
    big = np.repeat(np.repeat(small, 4, axis=0), 4, axis=1)
    pad = np.full((big.shape[0], 8, 3), bg, np.uint8)
    top = np.full((big.shape[0], small.shape[1], 3), bg, np.uint8)
    top[:small.shape[0]] = small
    return np.concatenate([top, pad, big], axis=1)


def main() -> int:
    from pixelview.params import ChainParams
    from pixelview.chain.pipeline import headless_pipeline
    from pixelview.scene.readers.load import load_scene
    from pixelview.sprites.render import SPRITE_DEFAULTS
    from pixelview.styles import apply_style, names
    from pixelview.testing.pictures import label

    OUT.mkdir(parents=True, exist_ok=True)

    def params(base: ChainParams) -> ChainParams:
        return base.apply(SPRITE_DEFAULTS).set("pixelate", pixel_size=PIXEL).set(
            "sprites", directions=DIRECTIONS, sprite_size=SIZE, frames=8)

    def titled(img, text):
        strip = np.full((16, img.shape[1], 3), 236, np.uint8)
        return np.concatenate([label(strip, text), img], axis=0)

    with headless_pipeline(load_scene(_model())) as pipe:
        rows = [titled(_row(_frames(pipe, params(apply_style(s)))), s) for s in names()]
        Image.fromarray(np.concatenate(rows, axis=0)).save(OUT / "styles_sheet.png")
        clean = apply_style("clean")
        rows = [titled(_row(_frames(pipe, params(clean.set("art", hue_shift=h)))),
                      f"clean, hue shift {h:g}") for h in (0.0, 0.5, 1.0)]
        Image.fromarray(np.concatenate(rows, axis=0)).save(OUT / "hue_shift.png")
    print(f"wrote {OUT / 'styles_sheet.png'} and {OUT / 'hue_shift.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
