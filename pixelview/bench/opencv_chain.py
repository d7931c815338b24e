"""The post chain on the CPU with OpenCV and numpy, for the side-by-side timing: greyscale (the
mean of R, G, B), ``cv2.GaussianBlur``, ``cv2.Canny`` (L2 gradient), pixelation by
``cv2.resize`` (nearest-exact: the block's centre pixel), outline blocks (blocks holding an edge
pixel; no sub-pixel refinement), a numpy ordered dither with the paper's matrix and the chain's
level table, and ``cv2.resize`` back to W x H.

It is what a CPU implementation built from OpenCV's primitives looks like, not a bit-exact twin:
OpenCV's Canny takes an 8-bit image, so the greyscale and the blur are rounded to 8 bits (the
chain's ``edge.canny_8bit`` mode), and it has no sub-pixel step. Only the settings the benchmark
uses are supported: ``pixelate.mode = center``, ``dither.mode = bayer`` with levels (no palette),
image edges."""

from __future__ import annotations

import numpy as np

from ..color import block_grid, to_codes
from ..params import ChainParams
from ..passes.dither import level_table
from ..reference.dither import thresholds as bayer_thresholds


def supported(params: ChainParams) -> bool:
    return (params.pixelate.mode == "center" and params.dither.mode == "bayer"
            and not params.dither.palette and params.edge.source == "image")


class OpenCVChain:
    """Stages 2-10 on an H x W x 3 uint8 display image with OpenCV + numpy."""

    def __init__(self, params: ChainParams) -> None:
        import cv2  # heavy: cv2

        if not supported(params):
            raise ValueError("the OpenCV chain supports center blocks, bayer levels and image "
                             "edges only")
        self.cv2 = cv2
        self.params = params
        t = level_table(params.dither.levels)            # (lo, hi, k, nearest) per code
        self.lo = to_codes(t[:, 0].astype(np.float64))
        self.hi = to_codes(t[:, 1].astype(np.float64))
        self.k = t[:, 2].astype(np.int16)
        oc = np.asarray(params.pixelate.outline_color, np.float64)
        self.outline_code = to_codes(oc)
        self._thr = {}
        self.mean3 = np.full((1, 3), 1.0 / 3.0, np.float32)

    def _thresholds(self, nby, nbx):
        key = (nby, nbx)
        if key not in self._thr:
            self._thr[key] = bayer_thresholds(nby, nbx, self.params.dither.dither_size
                                              ).astype(np.int16)[..., None]
        return self._thr[key]

    def run(self, C8: np.ndarray, coverage: np.ndarray | None = None) -> dict:
        cv2 = self.cv2
        p = self.params
        ep, P = p.edge, p.pixelate.pixel_size
        H, W = C8.shape[:2]
        nbx, nby = block_grid((W, H), P)
        gray = cv2.transform(C8, self.mean3)             # mean of R, G, B, rounded to 8 bits
        k = ep.blur_size
        blur = (cv2.GaussianBlur(gray, (k, k), ep.sigma, borderType=cv2.BORDER_REPLICATE)
                if k > 1 else gray)
        lo, hi = sorted((ep.low, ep.high))
        edges = cv2.Canny(blur, lo, hi, L2gradient=True)
        if W % P == 0 and H % P == 0:
            blocks = cv2.resize(C8, (nbx, nby), interpolation=cv2.INTER_NEAREST_EXACT)
            outline = cv2.resize(edges, (nbx, nby), interpolation=cv2.INTER_AREA) > 0
        else:                                            # partial border blocks
            cy = np.minimum(np.arange(nby) * P + P // 2, H - 1)
            cx = np.minimum(np.arange(nbx) * P + P // 2, W - 1)
            blocks = C8[cy][:, cx]
            e = np.zeros((nby * P, nbx * P), bool)
            e[:H, :W] = edges > 0
            outline = e.reshape(nby, P, nbx, P).any(axis=(1, 3))
        if p.pixelate.outline_width > 1:
            r = p.pixelate.outline_width - 1
            outline = cv2.dilate(outline.astype(np.uint8), np.ones((2 * r + 1,) * 2, np.uint8)) > 0
        # ordered dither: the upper level where the matrix entry <= k (eq. 10, 11)
        up = self._thresholds(nby, nbx) <= self.k[blocks]
        dithered = np.where(up, self.hi[blocks], self.lo[blocks])
        if coverage is not None:                         # background blocks keep their codes
            if W % P == 0 and H % P == 0:
                cov = coverage[P // 2::P, P // 2::P]
            else:
                cov = coverage[np.minimum(np.arange(nby) * P + P // 2, H - 1)][
                    :, np.minimum(np.arange(nbx) * P + P // 2, W - 1)]
            dithered = np.where(cov[..., None], dithered, blocks)
        dithered[outline] = self.outline_code
        final = cv2.resize(dithered, (W, H), interpolation=cv2.INTER_NEAREST)
        return {"edges": edges > 0, "outline": outline, "blocks": dithered, "final": final}
