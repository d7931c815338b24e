"""Sub-pixel accuracy study of eq. (8) (``docs/subpixel.md``).

Noise-free anti-aliased straight edges (exact area coverage of a half-plane, two grey levels,
``synthetic.straight_edge``) at several angles and seeded random sub-pixel offsets go through
the reference Canny (``edges.canny``: 3x3 Gaussian sigma 1, Sobel, OpenCV NMS, hysteresis,
sub-pixel). For every edge pixel at least ``MARGIN`` pixels from the border, the error is the
signed perpendicular distance of its refined point ``(x + dx, y + dy)`` to the true line.

Rules compared:

- ``spec``: ``edges.subpixel``, the rule of ``docs/algorithm.md`` stage 7: the parabola along
  the dominant axis, centred on the neighbour when that neighbour's magnitude is larger (an
  edge pixel that OpenCV's diagonal NMS keeps although it is not the maximum along the axis),
  so the offset may reach 1.5;
- ``spec8``: the same with ``edge.canny_8bit`` (the blur rounded to 8 bits);
- ``axis3``: ``edges.subpixel_axis3``, the first reading: 3 samples around the pixel only,
  vertex clamped to [-0.5, 0.5].

Run ``python -m pixelview.bench.subpixel_study`` (``--help`` for the options).
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ..params import EdgeParams
from ..reference.color import srgb_decode, srgb_encode
from ..reference.edges import canny, subpixel_axis3
from ..reference.synthetic import edge_line, halfplane_coverage

#: angles of the edge normal in degrees: axis, diagonal, the NMS sector borders and irrational
#: ones (10 e, 10 pi, 180/pi, 45 sqrt 2, 5 sqrt 2)
DEFAULT_ANGLES = (0.0, 5 * math.sqrt(2), 10.0, 22.5, 10 * math.e, 10 * math.pi, 37.0, 45.0,
                  180 / math.pi, 45 * math.sqrt(2), 67.5, 80.0, 90.0)
MARGIN = 4
LEVELS = (64.0, 192.0)


def edge_image(size: int, angle: float, offset: float, profile: str = "grey"):
    """The test image and its line. ``profile='grey'``: coverage mixed linearly in grey levels
    (``LEVELS``); ``'srgb'``: mixed in linear light, then sRGB-encoded (an image anti-aliased in
    linear light and displayed)."""
    line = edge_line(size, size, angle, offset)
    cov = halfplane_coverage(size, size, line)
    lo, hi = LEVELS
    if profile == "grey":
        return lo + (hi - lo) * cov, line
    llo, lhi = srgb_decode(lo / 255.0), srgb_decode(hi / 255.0)
    return 255.0 * srgb_encode(llo + (lhi - llo) * cov), line


def errors(angle: float, offsets, size: int = 48, rule: str = "spec", profile: str = "grey",
           params: EdgeParams | None = None) -> np.ndarray:
    """Signed perpendicular errors (pixels) of the refined edge points of all offsets."""
    p = params or EdgeParams()
    if rule == "spec8":
        p = p.replace(canny_8bit=True)
    out = []
    for off in offsets:
        img, line = edge_image(size, angle, float(off), profile)
        st = canny(img, p)
        e = st["edges"]
        sp = st["subpixel"] if rule != "axis3" else subpixel_axis3(
            st["gx"], st["gy"], st["magnitude"], e)
        ys, xs = np.nonzero(e)
        keep = ((xs >= MARGIN) & (xs < size - MARGIN) & (ys >= MARGIN) & (ys < size - MARGIN))
        xs, ys = xs[keep], ys[keep]
        out.append(line.signed_distance(xs + sp[ys, xs, 0], ys + sp[ys, xs, 1]))
    return np.concatenate(out) if out else np.zeros(0)


def offsets_for(n: int, seed: int) -> np.ndarray:
    """``n`` stratified random offsets in [-0.5, 0.5) (one per stratum, seeded)."""
    rng = np.random.default_rng(seed)
    return (np.arange(n) + rng.random(n)) / n - 0.5


def study(angles=DEFAULT_ANGLES, n_offsets: int = 32, size: int = 48, seed: int = 2023,
          rules=("spec", "spec8", "axis3"), profile: str = "grey") -> list[dict]:
    """One row per angle: ``n`` (edge points of the first rule) and per rule ``<rule>_mae``
    (mean |error|), ``<rule>_bias`` (mean signed error), ``<rule>_max``."""
    offs = offsets_for(n_offsets, seed)
    rows = []
    for ang in angles:
        row = {"angle": float(ang)}
        for r in rules:
            e = errors(ang, offs, size, r, profile)
            row.setdefault("n", len(e))
            row[f"{r}_mae"] = float(np.mean(np.abs(e))) if len(e) else float("nan")
            row[f"{r}_bias"] = float(np.mean(e)) if len(e) else float("nan")
            row[f"{r}_max"] = float(np.max(np.abs(e))) if len(e) else float("nan")
        rows.append(row)
    return rows


def markdown(rows: list[dict], rules) -> str:
    head = "| angle (deg) | points | " + " | ".join(
        f"{r} mean abs | {r} bias | {r} max" for r in rules) + " |"
    sep = "|" + "---|" * (2 + 3 * len(rules))
    lines = [head, sep]
    for row in rows:
        cells = [f"{row['angle']:.3f}", str(row["n"])]
        for r in rules:
            cells += [f"{row[f'{r}_mae']:.4f}", f"{row[f'{r}_bias']:+.4f}",
                      f"{row[f'{r}_max']:.3f}"]
        lines.append("| " + " | ".join(cells) + " |")
    cells = ["**mean over angles**", ""]
    for r in rules:
        cells += [f"**{np.mean([x[f'{r}_mae'] for x in rows]):.4f}**",
                  f"**{np.mean([x[f'{r}_bias'] for x in rows]):+.4f}**",
                  f"{np.max([x[f'{r}_max'] for x in rows]):.3f}"]
    lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--offsets", type=int, default=32, help="offsets per angle (default 32)")
    ap.add_argument("--size", type=int, default=48, help="image size (default 48)")
    ap.add_argument("--seed", type=int, default=2023)
    ap.add_argument("--profile", choices=("grey", "srgb"), default="grey")
    ap.add_argument("--rules", default="spec,spec8,axis3")
    a = ap.parse_args(argv)
    rules = tuple(a.rules.split(","))
    rows = study(n_offsets=a.offsets, size=a.size, seed=a.seed, rules=rules, profile=a.profile)
    print(markdown(rows, rules))
    return 0


if __name__ == "__main__":
    sys.exit(main())
