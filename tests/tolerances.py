"""The one tolerance table of the GPU-vs-reference parity tests (import it; do not copy numbers).

Each entry says how far a GPU stage (read back from a float target) may be from the float64
reference of ``pixelview.reference`` and in what sense:

- ``abs``: ``max |gpu - ref| <= tol``;
- ``absrel``: ``|gpu - ref| <= tol * max(1, |ref|)`` per value: absolute on the display range,
  relative above it (linear radiance can be far above 1, e.g. near a light, where float32 holds
  only ~7 significant digits);
- ``rel``: ``max |gpu - ref| <= tol * max(1, max |ref|)`` (relative to the stage's scale: grey
  values are 0..255, gradients up to ~1442);
- ``edge_fraction``: the number of differing edge pixels ``<= tol * max(1, ref edge count)``
  (float32 vs float64 flips NMS ties and threshold crossings on a few pixels);
- ``px``: ``max |gpu - ref|`` in pixels, over pixels that are edges in both;
- ``exact``: bit-exact (8-bit codes / level or palette indices equal everywhere).
"""

from __future__ import annotations

import numpy as np

TOLERANCES: dict[str, tuple[str, float]] = {
    "lighting": ("absrel", 1e-5),
    "display": ("abs", 1e-5),
    "gray": ("rel", 1e-5),
    "blur": ("rel", 1e-5),
    "gx": ("rel", 1e-5),
    "gy": ("rel", 1e-5),
    "magnitude": ("rel", 1e-5),
    "nms": ("edge_fraction", 1e-3),
    "edges": ("edge_fraction", 1e-3),
    "subpixel": ("px", 1e-4),
    "pixelated": ("abs", 1e-5),
    "dithered": ("exact", 0.0),
}


def check(stage: str, gpu, ref, mask=None) -> tuple[bool, str]:
    """Compare ``gpu`` with ``ref`` under ``TOLERANCES[stage]``; returns ``(ok, message)``.
    ``mask`` (H x W bool) restricts ``px`` comparisons to some pixels: pass the pixels that are
    edges in both maps (default: all pixels)."""
    kind, tol = TOLERANCES[stage]
    g = np.asarray(gpu, dtype=np.float64)
    r = np.asarray(ref, dtype=np.float64)
    if g.shape != r.shape:
        return False, f"{stage}: shape {g.shape} != reference {r.shape}"
    if kind == "abs":
        err = float(np.max(np.abs(g - r))) if g.size else 0.0
        return err <= tol, f"{stage}: max abs error {err:.3g} (tolerance {tol:g})"
    if kind == "absrel":
        err = np.abs(g - r) / np.maximum(1.0, np.abs(r)) if g.size else np.zeros(1)
        worst = float(err.max())
        return worst <= tol, (f"{stage}: max error {worst:.3g} (tolerance {tol:g}, absolute up "
                              "to 1, relative above)")
    if kind == "rel":
        scale = max(1.0, float(np.max(np.abs(r)))) if r.size else 1.0
        err = float(np.max(np.abs(g - r))) if g.size else 0.0
        return err <= tol * scale, (f"{stage}: max error {err:.3g} at scale {scale:.4g} "
                                    f"(tolerance {tol:g} relative)")
    if kind == "edge_fraction":
        ge, re_ = g != 0, r != 0
        diff = int(np.count_nonzero(ge != re_))
        allowed = tol * max(1, int(np.count_nonzero(re_)))
        return diff <= allowed, (f"{stage}: {diff} pixels differ of {int(re_.sum())} edge "
                                 f"pixels (tolerance {tol:.3%})")
    if kind == "px":
        m = np.ones(g.shape[:2], dtype=bool) if mask is None else np.asarray(mask, bool)
        err = float(np.max(np.abs(g[m] - r[m]))) if m.any() else 0.0
        return err <= tol, f"{stage}: max offset error {err:.3g} px (tolerance {tol:g} px)"
    diff = int(np.count_nonzero(g != r))
    return diff == 0, f"{stage}: {diff} values differ (must be bit-exact)"
