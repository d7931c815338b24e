"""The continuous orbit with the surface texels' snapped colours kept on the screen block grid
(docs/stability.md, "The continuous orbit": why the surface texels leave the screen grid).

Each block takes its centre sample as on the screen grid, but the G-buffer snaps that
sample's attributes to the centre of a texel one block wide (``gbuffer.frag``, TEXEL_SNAP)
and the dither takes the texel's entry: a block then shows its texel's colour, and changes
only when its centre crosses into another texel. The chain has no parameter for this (it is
not a mode: it measures why there is none); the script swaps ``chain.texels.surface_grid``
for one that keeps the screen grid. Run: ``.venv/bin/python scripts/orbit_snapped_screen.py``
(about 20 s).
"""

from __future__ import annotations

import pixelview.chain.pipeline as pipeline_module
from pixelview.bench import stability as st
from pixelview.chain.pipeline import headless_pipeline
from pixelview.params import ChainParams


def snapped_screen(params):
    """The screen grid, the G-buffer snapped to texels of one block, the surface dither."""
    if params.pixelate.grid != "surface":
        return params, 0
    return params.set("pixelate", grid="screen").set("dither", anchor="surface"), 1


VARIANTS = (("screen grid (today)", {}),
            ("screen grid, no dither", {"dither": {"mode": "none"}}),
            ("screen grid + snapped texel colour", {"pixelate": {"grid": "surface"}}),
            ("screen grid + snapped texel colour, no dither",
             {"pixelate": {"grid": "surface"}, "dither": {"mode": "none"}}))


def main() -> None:
    pipeline_module.surface_grid = snapped_screen
    base = ChainParams().set("camera", distance=st.DISTANCE)
    print("| projection | blocks | spurious (mean) |\n|---|---|---:|")
    with headless_pipeline(st._scene(None)) as pipe:
        for proj in ("orthographic", "perspective"):
            for label, changes in VARIANTS:
                p = st.bench_params((480, 300), proj, True, "screen", base).apply(changes)
                frac, *_ = st.run_sequence(pipe, p, "orbit", 9)
                print(f"| {proj} | {label} | {100 * frac:.3f} % |", flush=True)


if __name__ == "__main__":
    main()
