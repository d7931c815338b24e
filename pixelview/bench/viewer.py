"""The viewer's frame rate (issue 3): the same ``ViewerCore`` the window runs (chain, generated
panel, statistics overlay, our ImGui renderer) on the bench's EGL context, drawing into an
offscreen framebuffer of the window's size. What it leaves out is only the window system's
swap and present (under Xvfb a copy of the framebuffer). The old rows are the viewer as it was
before issue 13 (the W x H upscale pass, then its draw into the window; the overlay's per-pass
times measured in every frame), measured in the same run."""

from __future__ import annotations

from ..chain.pipeline import Pipeline
from ..scene.default import default_scene_path
from ..scene.readers.load import load_scene
from .timing import measure


def viewer_rows(gpu, window=(1280, 720), warmup: int = 3, frames: int = 15,
                batches: int = 1) -> list:
    """The rows, measured in ``batches`` sweeps (old and new present paths alternate, so a
    burst of load from another process hits both); each row keeps its best batch."""
    best: dict = {}
    for _ in range(max(1, batches)):
        for r in _viewer_sweep(gpu, window, warmup, frames):
            prev = best.get(r["label"])
            if prev is None or r["total"]["median_ms"] < prev["total"]["median_ms"]:
                best[r["label"]] = r
    return list(best.values())


def _viewer_sweep(gpu, window, warmup: int, frames: int) -> list:
    from ..viewer.core import ViewerCore, ViewerOptions  # heavy: imgui_bundle, scipy

    rows = []
    for label, resolution, present in (
            ("fast path (the viewer's start on llvmpipe)", "block", "blocks"),
            ("fast path, old path (W x H upscale pass, then the window draw; per-pass times "
             "every frame)", "block", "gpu"),
            ("paper path (lighting.resolution = full)", "full", "blocks"),
            ("paper path, old path", "full", "gpu")):
        res = gpu.resources("bench viewer window")
        target = res.framebuffer([res.texture(window, 4)])
        pipe = Pipeline(gpu)
        core = ViewerCore(gpu, pipe, load_scene,
                          ViewerOptions(window_size=window, model=str(default_scene_path())))
        try:
            if present == "gpu":        # the viewer as it was, for comparison in the same run
                core.apply(present="gpu", timing_every=1)
            core.loader.wait()
            core.render(target, 1 / 60)
            core.apply(params=core.params.set("lighting", resolution=resolution), message=None)
            st = measure(lambda: core.render(target, 1 / 60), gpu.finish, warmup, frames)
            frame = core.frame
            rows.append({"label": label, "window": list(window), "present": present,
                         "render_size": list(frame.size) if frame else None,
                         "panel": core.show_panel, "overlay": core.show_overlay,
                         "total": st.to_dict(), "fps": round(1e3 / st.median, 2)})
        finally:
            core.release()
            pipe.release()
            res.release()
    return rows
