"""Does a rendered frame show anything of the loaded model?

A model can load cleanly and still leave a frame of pure background: one outlying vertex makes
the camera frame enormous bounds and every triangle shrinks below a pixel, or a camera setting
(zoom, a pitch through the model) looks away from it. The CLI prints :func:`empty_frame_warning`
as a warning and the viewer shows it in its banner, so a blank image never passes silently.
"""

from __future__ import annotations

import numpy as np

from ..scene.mesh import world_boxes


def empty_frame_warning(frame, scene) -> str | None:
    """One line when ``frame`` (a rendered model frame) covers no pixel of ``scene``, else None.

    Coverage is read from the G-buffer's object ids (0 = background), which every model frame
    fills."""
    if scene is None or not getattr(scene, "items", None) or "ids" not in frame.textures:
        return None
    if bool((frame.read("ids") > 0).any()):
        return None
    with np.errstate(all="ignore"):
        boxes = world_boxes(scene.items)
    span = float(np.max(boxes[:, 1].max(axis=0) - boxes[:, 0].min(axis=0)))
    edge = _typical_edge(scene)
    hint = ""
    if span > 0 and (edge <= 0 or span / edge > max(frame.size)):
        hint = (f"; its bounds span {span:.3g} units, its triangles about {edge:.3g}, so each "
                "is smaller than a pixel (an outlying vertex or node?)")
    return (f"the frame shows nothing of the model ({scene.triangle_count} triangles): only "
            f"background{hint}; check the camera parameters or the file")


def _typical_edge(scene, sample: int = 1000, items: int = 64) -> float:
    """The median edge length (world units) of up to ``sample`` triangles of each of up to
    ``items`` distinct meshes (instances share their arrays: one is enough)."""
    lengths, seen = [], set()
    for it in scene.items:
        if id(it.indices) in seen or len(seen) >= items:
            continue
        seen.add(id(it.indices))
        tri = it.indices.reshape(-1, 3)[:sample]
        if not tri.size:
            continue
        p = it.positions.astype(np.float64)
        scale = float(abs(np.linalg.det(it.transform[:3, :3])) ** (1 / 3))   # mean scale
        e = np.linalg.norm(p[tri[:, 1]] - p[tri[:, 0]], axis=1) * scale
        lengths.append(e)
    return float(np.median(np.concatenate(lengths))) if lengths else 0.0
