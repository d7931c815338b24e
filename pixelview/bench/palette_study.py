"""Measures the palette dither rules of stage 9 (``docs/palettes.md``): the original 'segment'
rule against 'pair', on the float64 reference.

    python -m pixelview.bench.palette_study -o docs/palettes.md --images docs/images

Error measures, all in OKLab (x 100, so 1 unit ~ half a just-noticeable difference):

- *random colours* (4096 uniformly drawn 8-bit colours, each filling an 8 x 8 dither cell): the
  **area error** ``|ok(C) - ok(mean of the cell's pixels in linear light)|`` (what the eye sees
  from afar), the **spread** ``sqrt(t (1 - t)) |ok(p1) - ok(p2)|`` (the texture a cell shows)
  and its chroma part (hue noise);
- *renders* (the bundled scene and the test primitives, two views each, the chain's block
  colours, covered blocks only): the area error after an 8 x 8 box filter in linear light,
  and the mean chroma distance of each output pixel to its input (hue noise);
- *grey ramp* (every grey code): the mean chroma of the output pixels (0 = only greys used).
"""

from __future__ import annotations

import argparse
import colorsys
from pathlib import Path

import numpy as np
from scipy import ndimage

from ..chain.pipeline import headless_pipeline
from ..color import to_codes
from ..image_files import pil
from ..palettes import load_palette
from ..params import ChainParams, DitherParams
from ..reference.color import srgb_decode
from ..reference.dither import dither
from ..reference.palette_rule import oklab
from ..scene.default import load_default_scene

PALETTES = ("pico8", "nes", "cga", "gameboy", "grey4")


def _cells(colors: np.ndarray) -> np.ndarray:
    """One 8 x 8 cell per colour: an 8 x 8n image."""
    return np.repeat(np.repeat(colors[None], 8, axis=0), 8, axis=1)


def random_colours(pal, rule: str, n: int = 4096, seed: int = 2023) -> dict:
    rng = np.random.default_rng(seed)
    cols = rng.integers(0, 256, (n, 3)) / 255.0
    out = dither(_cells(cols), DitherParams(palette_rule=rule), palette=pal)
    lin = srgb_decode(out).reshape(8, n, 8, 3)
    mean = lin.mean(axis=(0, 2))
    area = np.linalg.norm(oklab(mean) - oklab(srgb_decode(cols)), axis=1)
    ok = oklab(lin).reshape(8, n, 8, 3)
    okm = ok.mean(axis=(0, 2))
    dev = ok - okm[None, :, None, :]
    spread = np.sqrt((dev ** 2).sum(-1).mean(axis=(0, 2)))
    chroma = np.sqrt((dev[..., 1:] ** 2).sum(-1).mean(axis=(0, 2)))
    return {"area": 100 * area.mean(), "spread": 100 * spread.mean(),
            "chroma": 100 * chroma.mean()}


def grey_ramp(pal, rule: str) -> dict:
    greys = np.repeat(np.arange(256)[:, None] / 255.0, 3, axis=1)
    out = dither(_cells(greys), DitherParams(palette_rule=rule), palette=pal)
    ok = oklab(srgb_decode(out)).reshape(-1, 3)
    return {"chroma": 100 * np.hypot(ok[:, 1], ok[:, 2]).mean()}


def renders_error(images, pal, rule: str) -> dict:
    area, hue = [], []
    for img, cov in images:
        out = dither(img, DitherParams(palette_rule=rule), palette=pal)
        q = to_codes(img, np.float64) / 255
        box = lambda a: np.stack([ndimage.uniform_filter(srgb_decode(a)[..., k], 8,
                                                         mode="nearest") for k in range(3)], -1)
        a = oklab(box(q)[cov])
        b = oklab(box(out)[cov])
        area.append(np.linalg.norm(a - b, axis=1).mean())
        oi, oo = oklab(srgb_decode(q)[cov]), oklab(srgb_decode(out)[cov])
        hue.append(np.linalg.norm(oi[:, 1:] - oo[:, 1:], axis=1).mean())
    return {"area": 100 * float(np.mean(area)), "hue": 100 * float(np.mean(hue))}


def render_images(size=(480, 300)):
    """Block colours (and coverage) of the bundled scene and the test primitives, two views
    each, as the chain computes them (GPU)."""
    out = []
    with headless_pipeline() as pipe:
        scenes = [load_default_scene()]
        from ..testing.scenes import primitive_scene  # heavy: trimesh
        scenes.append(primitive_scene())
        for sc in scenes:
            pipe.set_scene(sc)
            for yaw in (35.0, 120.0):
                p = ChainParams().set("output", size=size).set("camera", yaw=yaw) \
                    .set("dither", mode="none", levels=256)
                f = pipe.render(p)
                pix = f.read("pixelated").astype(np.float64)
                cov = f.read("color")[..., 3][2::4, 2::4][:pix.shape[0], :pix.shape[1]] > 0.5
                out.append((pix[..., :3], cov))
    return out


def table(images) -> str:
    lines = ["| palette | rule | random: area error | random: spread | random: hue spread | "
             "renders: area error | renders: hue noise | grey ramp: chroma |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    for name in PALETTES:
        pal = load_palette(name)
        for rule in ("segment", "pair"):
            r = random_colours(pal, rule)
            g = grey_ramp(pal, rule)
            im = renders_error(images, pal, rule) if images else {"area": float("nan"),
                                                                   "hue": float("nan")}
            lines.append(f"| {name} | {rule} | {r['area']:.2f} | {r['spread']:.2f} | "
                         f"{r['chroma']:.2f} | {im['area']:.2f} | {im['hue']:.2f} | "
                         f"{g['chroma']:.2f} |")
    return "\n".join(lines)


def comparison_image(images, path, palette="pico8") -> None:
    """Rows: the input blocks, 'segment', 'pair' on a render, a grey ramp and a hue ramp."""
    Image = pil()[0]

    pal = load_palette(palette)
    img, cov = images[0]
    ys, xs = np.nonzero(cov)
    sl = (slice(max(0, ys.min() - 2), ys.max() + 3), slice(max(0, xs.min() - 2), xs.max() + 3))
    crop, ccov = img[sl], cov[sl]
    w = crop.shape[1]
    grey = np.repeat(np.repeat(np.linspace(0, 1, w)[None, :, None], 3, 2), 16, 0)
    hue = np.array([[colorsys.hsv_to_rgb(h, 0.5, v) for h in np.linspace(0, 1, w)]
                    for v in np.linspace(0.25, 1, 24)])
    cols = []
    for src in (None, "segment", "pair"):
        parts = []
        for a, m in ((crop, ccov), (grey, None), (hue, None)):
            d = a if src is None else dither(a, DitherParams(palette_rule=src), palette=pal)
            if m is not None:               # the chain does not dither the background
                d = np.where(m[..., None], d, to_codes(a, np.float64) / 255)
            parts.append(d)
            parts.append(np.full((3, w, 3), 0.1))
        cols.append(np.concatenate(parts, 0))
        cols.append(np.full((cols[-1].shape[0], 3, 3), 0.1))
    out = np.concatenate(cols, 1)
    Image.fromarray(to_codes(out)).resize(
        (out.shape[1] * 4, out.shape[0] * 4), Image.NEAREST).save(path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-o", "--output")
    ap.add_argument("--images")
    ap.add_argument("--no-renders", action="store_true", help="skip the GPU renders")
    args = ap.parse_args(argv)
    images = [] if args.no_renders else render_images()
    t = table(images)
    print(t)
    if args.images and images:
        Path(args.images).mkdir(parents=True, exist_ok=True)
        comparison_image(images, Path(args.images) / "palette_rule_pico8.png")
    if args.output:
        Path(args.output).write_text(t + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
