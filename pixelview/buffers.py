"""Buffer export (``output.buffers``): depth, normal and object-ID images beside a render, a
screenshot or a sprite sheet, for 2-D lighting in game engines (``docs/algorithm.md``,
"Buffer export").

Each buffer is the G-buffer sampled at the block centres (the sample the block's colour comes
from in ``center`` mode), so one buffer pixel lines up with one pixel-art pixel:

- ``depth``: 16-bit grey PNG; 0 = background, else ``1 + round(65534 (far - z) / (far - near))``
  (near = bright), ``near``/``far`` the nearest and farthest covered samples (written in the PNG
  text chunk ``pixelview-depth`` and in a sprite atlas).
- ``normal``: RGBA8 PNG, view-space unit normal as ``round(255 (0.5 n + 0.5))`` with x right, y
  up, z towards the viewer (the "OpenGL" green-up convention of Godot, Unity and most 2-D
  lighting); alpha = coverage, background ``(128, 128, 255, 0)``.
- ``ids``: 16-bit grey PNG of the object ID (0 = background, the draw item's ``object_id``).
- ``lines``: 8-bit grey PNG of the line blocks (issue 20, docs/lines.md): 0 = no line,
  128 = an inner line (or, without the line stage, any outline block), 255 = an outer line, so
  an engine can recolour or hide lines at run time.
- ``motion`` (a frame that wrote motion vectors: an animated sprite sheet): RGBA8 PNG, where
  the surface point of each pixel-art pixel was in the previous frame, relative to it, in
  pixel-art pixels (blocks; x right, y down): ``R, G = clip(128 + round(16 dx), 0, 255),
  clip(128 + round(16 dy), 0, 255)`` (1/16 pixel steps, -8..+7.94 pixels), ``B = 0``,
  ``A = 255`` where covered, background ``(128, 128, 0, 0)``; the encoding is in the PNG text
  chunk ``pixelview-motion``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .color import block_centres, block_grid
from .image_files import atomic, pil


def block_buffers(frame) -> dict:
    """``depth`` (nby x nbx), ``normal`` (nby x nbx x 3) and ``ids`` (nby x nbx) of a Frame
    at its block centres."""
    W, H = frame.size
    P = frame.pixel_size
    depth = frame.read("depth").astype(np.float64)
    normal = frame.read("normal").astype(np.float64)
    ids = frame.read("ids").astype(np.float64)
    nbx, nby = block_grid((W, H), P)
    lines = line_classes(frame, (nby, nbx))
    motion = frame.read("motion").astype(np.float64) if "motion" in frame.stages else None
    block_gb = depth.shape == (nby, nbx) and P > 1     # block-resolution G-buffer
    cx, cy = block_centres(W, H, P, block_gb)
    if block_gb:
        out = {"depth": depth, "normal": normal, "ids": ids, "lines": lines}
    else:
        sel = (cy[:, None], cx[None, :])
        out = {"depth": depth[sel], "normal": normal[sel], "ids": ids[sel], "lines": lines}
        if motion is not None and motion.shape[:2] == depth.shape:
            motion = motion[sel]
    if motion is not None:      # previous position - this sample's pixel centre, in blocks
        dx = (motion[..., 0] - (cx[None, :] + 0.5)) / P
        dy = (motion[..., 1] - (cy[:, None] + 0.5)) / P
        out["motion"] = np.stack([dx, dy, motion[..., 3] > 0], axis=-1)
    return out


def line_classes(frame, shape) -> np.ndarray:
    """nby x nbx uint8: 0 = no line, 1 = inner (or unclassified), 2 = outer line block."""
    if "lines" in frame.stages and frame.plan is not None and frame.plan.line_draw:
        st = frame.read("lines")
        return np.where(st[..., 0] > 0.5, np.where(st[..., 1] > 0.5, 2, 1), 0).astype(np.uint8)
    if "outline" in frame.stages:
        return (frame.read("outline") > 0.5).astype(np.uint8)
    return np.zeros(shape, np.uint8)


#: the grey of each line class in the ``lines`` PNG
LINE_GREY = np.array([0, 128, 255], np.uint8)


def depth_range(depths) -> tuple[float, float]:
    """(near, far) over the covered samples of several depth arrays; (0, 1) if none."""
    vals = [d[d > 0] for d in depths if np.any(d > 0)]
    if not vals:
        return 0.0, 1.0
    v = np.concatenate(vals)
    return float(v.min()), float(v.max())


def encode(buffers: dict, near: float, far: float) -> dict:
    """The PNG arrays of ``block_buffers`` output: depth and ids uint16, normal RGBA uint8."""
    z = buffers["depth"]
    cov = z > 0
    span = max(far - near, 1e-30)
    d16 = np.where(cov, 1 + np.rint(65534 * np.clip((far - z) / span, 0, 1)), 0)
    n = buffers["normal"]
    ln = np.linalg.norm(n, axis=-1, keepdims=True)
    unit = np.where(ln > 0, n / np.where(ln > 0, ln, 1), 0)
    rgb = np.rint(255 * (0.5 * unit + 0.5)).astype(np.uint8)
    rgb[~cov] = (128, 128, 255)
    nrm = np.concatenate([rgb, (cov * 255).astype(np.uint8)[..., None]], axis=-1)
    ids = np.clip(np.rint(buffers["ids"]), 0, 65535).astype(np.uint16)
    out = {"depth": d16.astype(np.uint16), "normal": nrm, "ids": ids,
           "lines": LINE_GREY[np.asarray(buffers["lines"], np.intp)]}
    if "motion" in buffers:
        out["motion"] = encode_motion(buffers["motion"])
    return out


MOTION_ENCODING = ("R, G = clip(128 + round(16 d), 0, 255) of the previous position minus "
                   "this pixel, in pixels (x right, y down); B = 0; A = 255 covered")


def encode_motion(m: np.ndarray) -> np.ndarray:
    """``block_buffers``' motion (nby x nbx x (dx, dy, covered)) as RGBA8 (module docstring)."""
    cov = m[..., 2] > 0
    d = np.where(cov[..., None], np.nan_to_num(m[..., :2]), 0.0)
    rg = np.clip(128 + np.rint(16 * d), 0, 255).astype(np.uint8)
    out = np.zeros(m.shape[:2] + (4,), np.uint8)
    out[..., :2] = rg
    out[..., 3] = cov * 255
    return out


def _save(path: Path, a: np.ndarray, text: dict | None = None, scale: int = 1) -> Path:
    Image, PngInfo = pil()

    if scale > 1:
        a = np.repeat(np.repeat(a, scale, axis=0), scale, axis=1)
    img = Image.fromarray(np.ascontiguousarray(a))        # uint16 2-D: mode I;16
    info = PngInfo()
    for k, v in (text or {}).items():
        info.add_text(k, v)

    with atomic(path) as tmp:
        img.save(tmp, format="PNG", pnginfo=info)
    return path


def buffer_paths(image_path) -> dict:
    """``OUT.png`` -> ``OUT.depth.png``, ``OUT.normal.png``, ``OUT.ids.png``,
    ``OUT.lines.png`` (and ``OUT.motion.png`` where a frame wrote motion vectors)."""
    p = Path(image_path)
    stem = p.with_suffix("")
    return {k: stem.with_name(f"{stem.name}.{k}.png")
            for k in ("depth", "normal", "ids", "lines", "motion")}


def write_arrays(image_path, arrays: dict, near: float, far: float, scale: int = 1) -> list:
    """Write encoded buffers beside ``image_path`` (each block ``scale`` pixels wide)."""
    text = {"pixelview-depth": json.dumps({"near": near, "far": far, "background": 0,
                                           "encoding": "1 + round(65534 (far - z) / (far - "
                                                       "near))"})}
    texts = {"depth": text, "motion": {"pixelview-motion": MOTION_ENCODING}}
    out = []
    for name, path in buffer_paths(image_path).items():
        if name not in arrays:
            continue
        out.append(_save(path, arrays[name], texts.get(name), scale))
    return out


def write_frame_buffers(image_path, frame, image_size=None) -> list:
    """The buffers of one frame beside its image. ``image_size`` (W, H) of the written image:
    the block samples are repeated to match it (a full-resolution screenshot repeats each
    block sample PixelSize times, times its upscale)."""
    bufs = block_buffers(frame)
    near, far = depth_range([bufs["depth"]])
    arrays = encode(bufs, near, far)
    W, H = frame.size
    P = frame.pixel_size
    if image_size is None:
        image_size = (W, H)
    scale = max(1, int(image_size[0]) // max(1, W)) * P
    out = []
    for k, a in arrays.items():
        big = np.repeat(np.repeat(a, scale, axis=0), scale, axis=1)
        arrays[k] = big[:int(image_size[1]), :int(image_size[0])]
    out += write_arrays(image_path, arrays, near, far)
    return out
