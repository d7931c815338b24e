"""docs/images for docs/sprites.md: a GIF preview of a walking character (one clip x direction
written by ``pixelview sprites --format gif``), its frames read back as a strip, and the layers
of the ``.aseprite`` file read back with the tests' independent reader and drawn as PNG.

    PYTHONPATH=. python scripts/sprite_images.py [OUT_DIR]     (default docs/images)
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

from pixelview.testing import ase_reader
from pixelview.testing.testdata import models_dir

ROOT = Path(__file__).resolve().parents[1]
MODELS = models_dir()

MODEL = MODELS / "animated" / "lumberjack" / "lumberjack.glb"
ARGS = ["--directions", "4", "--size", "64", "--pixel-size", "2", "--palette", "pico8",
        "--animation", "0", "--frames", "8", "--buffers", "--trim"]


def checker(h: int, w: int, k: int = 8) -> np.ndarray:
    yy, xx = np.mgrid[:h, :w]
    v = np.where(((yy // k) + (xx // k)) % 2 == 0, 236, 250).astype(np.uint8)
    return np.stack([v, v, v], -1)


def over(rgba: np.ndarray) -> np.ndarray:
    """RGBA over a light checkerboard (transparency visible)."""
    bg = checker(*rgba.shape[:2]).astype(np.float64)
    a = rgba[..., 3:4] / 255.0
    return np.rint(rgba[..., :3] * a + bg * (1 - a)).astype(np.uint8)


def up(a: np.ndarray, k: int) -> np.ndarray:
    return np.repeat(np.repeat(a, k, axis=0), k, axis=1)


def ids_colours(rgba: np.ndarray) -> np.ndarray:
    ids = rgba[..., 0].astype(np.int64) + 256 * rgba[..., 1].astype(np.int64)
    rng = np.random.default_rng(7)
    lut = rng.integers(60, 255, (int(ids.max()) + 1, 3)).astype(np.uint8)
    out = np.zeros(rgba.shape, np.uint8)
    out[..., :3] = lut[ids]
    out[..., 3] = rgba[..., 3]
    return out


def label(img: Image.Image, text: str) -> Image.Image:
    out = Image.new("RGB", (img.width, img.height + 16), (255, 255, 255))
    out.paste(img, (0, 16))
    ImageDraw.Draw(out).text((4, 2), text, fill=(20, 20, 20))
    return out


def main(out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        sheet = Path(tmp) / "lumberjack.png"
        subprocess.run([sys.executable, "-m", "pixelview", "sprites", str(MODEL), "-o",
                        str(sheet), *ARGS, "--format", "png", "aseprite", "gif"], check=True)
        gifs = sorted(Path(tmp).glob("lumberjack.*.gif"))
        gif = gifs[1]                                     # the second direction
        big = []
        with Image.open(gif) as im:
            durations = []
            for k in range(im.n_frames):
                im.seek(k)
                big.append(up(np.asarray(im.convert("RGBA")), 3))
                durations.append(im.info["duration"])
        # the docs GIF: the writer's own output at --scale 3 (the same colour table)
        big_sheet = Path(tmp) / "x3" / "lumberjack.png"
        big_sheet.parent.mkdir()
        subprocess.run([sys.executable, "-m", "pixelview", "sprites", str(MODEL), "-o",
                        str(big_sheet), *ARGS, "--scale", "3", "--format", "gif"], check=True,
                       capture_output=True)
        (out_dir / "sprites_gif_preview.gif").write_bytes(
            (big_sheet.parent / gif.name).read_bytes())
        strip = np.concatenate([over(f) for f in big], axis=1)
        label(Image.fromarray(strip), f"{gif.name}: {len(big)} frames, "
              f"{', '.join(str(d) for d in durations)} ms (read back with Pillow)") \
            .save(out_dir / "sprites_gif_frames.png", optimize=True)

        ase = ase_reader.read(sheet.with_suffix(".aseprite"))
        rows = []
        for li, layer in enumerate(ase["layers"]):
            cells = []
            for fi in range(0, 8, 2):                    # frames 0, 2, 4, 6 of the first tag
                px = ase_reader.frame_rgba(ase, fi, li)
                if layer["name"] == "ids":
                    px = ids_colours(px)
                cells.append(over(up(px, 3)))
            rows.append(np.asarray(label(Image.fromarray(np.concatenate(cells, axis=1)),
                                         f"layer {li}: {layer['name']}"
                                         + ("" if layer["visible"] else " (hidden)"))))
        tags = ", ".join(t["name"] for t in ase["tags"])
        grid = label(Image.fromarray(np.concatenate(rows, axis=0)),
                     f"lumberjack.aseprite read back: {len(ase['frames'])} frames, "
                     f"{ase['depth']} bpp, tags {tags}")
        grid.save(out_dir / "sprites_aseprite_layers.png", optimize=True)
    print(f"wrote {out_dir}/sprites_gif_preview.gif, sprites_gif_frames.png, "
          "sprites_aseprite_layers.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "images")
