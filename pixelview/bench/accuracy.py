"""Error against the float64 reference (``pixelview.reference``).

The reference has no rasteriser: the truth of a frame is computed from the G-buffer of the
full-resolution paper path as the GPU rasterised it (albedo codes, normals, depth), through the
float64 lighting (stage 1), the display image (stage 2) and the float64 post chain (stages 3-10)
with the exact settings (exact hysteresis, edges and lighting at full resolution, fp32). A speed
knob is then judged by how far the GPU's final image, edges, outline blocks and sub-pixel offsets
are from that truth."""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from ..color import to_codes
from ..params import ChainParams
from ..reference import lighting as rlight
from ..reference.chain import post_chain
from ..reference.color import display_image, srgb_decode


def exact_params(params: ChainParams) -> ChainParams:
    """``params`` with every approximation knob at its exact setting: the reference's
    parameters for a speed knob's frame (eq. 8's sub-pixel refinement on: switching it off is
    judged by what it loses)."""
    return (params.set("edge", hysteresis_passes=0, resolution="full", precision="fp32",
                       subpixel=True)
            .set("lighting", resolution="full"))


def reference_frame(frame, params: ChainParams) -> dict:
    """The float64 truth of ``frame`` (a full-resolution paper-path frame rendered with
    ``RenderRequest.everything()``): the reference post chain's stages plus ``C`` and
    ``final8`` (H x W x 3 uint8 codes)."""
    p = exact_params(params)
    cov = frame.read("depth") > 0
    lit = rlight.lit_of_frame(frame, p.lighting)
    C = display_image(lit, cov, p.output.background)
    out = post_chain(C, p, coverage=cov)
    out["C"] = C
    out["final8"] = to_codes(out["final"][..., :3])
    return out


def final8(frame) -> np.ndarray:
    return to_codes(frame.read("final")[..., :3])


def image_errors(got8: np.ndarray, ref8: np.ndarray) -> dict:
    """PSNR (dB, RGB, peak 255), max abs error and share of differing pixels of two 8-bit
    images."""
    d = got8.astype(np.float64) - ref8.astype(np.float64)
    mse = float(np.mean(d * d))
    psnr = float("inf") if mse == 0 else 10.0 * math.log10(255.0 ** 2 / mse)
    return {"psnr_db": round(psnr, 3) if math.isfinite(psnr) else None,
            "identical": mse == 0,
            "max_abs": int(np.max(np.abs(d))) if d.size else 0,
            "pixels_differing": round(float(np.mean(np.any(d != 0, axis=-1))), 6)}


def frame_errors(frame, ref: dict) -> dict:
    """Errors of a GPU ``frame`` (rendered with ``RenderRequest.everything()``) against the
    truth ``ref``:
    the final image, the outline blocks, the full-resolution edge map (when the frame has one)
    and the sub-pixel offsets on the pixels that are edges in both."""
    out = image_errors(final8(frame), ref["final8"])
    ref_outline = np.asarray(ref["outline"], bool)
    out["outline_mismatch"] = out["outline_near_precision"] = out["outline_near_recall"] = None
    if "outline" in frame.stages:
        got = frame.read("outline") > 0.5
        out["outline_mismatch"] = round(
            float(np.count_nonzero(got != ref_outline)) / max(1, int(ref_outline.sum())), 6)
        # within one block: the share of the GPU's outline blocks next to (or on) a reference
        # outline block, and of the reference's next to one of the GPU's
        near = np.ones((3, 3), bool)
        ref_d = ndimage.binary_dilation(ref_outline, near)
        got_d = ndimage.binary_dilation(got, near)
        out["outline_blocks"] = int(got.sum())
        out["outline_near_precision"] = round(float((got & ref_d).sum()) / max(1, got.sum()), 6)
        out["outline_near_recall"] = round(float((ref_outline & got_d).sum())
                                           / max(1, ref_outline.sum()), 6)
    H, W = ref["edges"].shape
    out["edge_mismatch"] = None
    out["subpixel_bias_px"] = None
    out["subpixel_mae_px"] = None
    if "edges" in frame.stages:
        ge = frame.read("edges") > 0.5
        if ge.shape == (H, W):
            re_ = np.asarray(ref["edges"], bool)
            out["edge_mismatch"] = round(
                float(np.count_nonzero(ge != re_)) / max(1, int(re_.sum())), 6)
            both = ge & re_
            if both.any():
                rs = np.asarray(ref["subpixel"], np.float64)
                gs = (frame.read("subpixel").astype(np.float64) if "subpixel" in frame.stages
                      else np.zeros_like(rs))
                # the offset along the dominant axis (one of dx, dy is 0)
                d = (gs[..., 0] + gs[..., 1] - rs[..., 0] - rs[..., 1])[both]
                out["subpixel_bias_px"] = round(float(np.mean(d)), 6)
                out["subpixel_mae_px"] = round(float(np.mean(np.abs(d))), 6)
    out["edge_pixels_ref"] = int(np.count_nonzero(ref["edges"]))
    out["outline_blocks_ref"] = int(ref_outline.sum())
    return out
