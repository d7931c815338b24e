"""The viewer playing an animated shared character at 1280 x 720 on the fast path (issue 21
goal 2; docs/benchmarks.md, "The viewer playing a character"): ``ViewerCore`` drawing into an
offscreen framebuffer of the window's size (chain, panel, overlay, our ImGui renderer; only the
window system's swap left out, as scripts/viewer_lod_fps.py), ``lighting.resolution = block``,
``lod.mode = auto`` (levels waited for first), the model's first clip playing at 60 Hz steps;
the clip's time is checked to advance, so every timed frame poses the character anew. Batches
playing alternate with batches paused (the same frames, static: what the animation adds); the
last line is the goal's number, the best playing batch's frame rate.

    PYTHONPATH=$PWD flock -x $LOCK python scripts/viewer_anim_fps.py [MODEL] [BATCHES]
"""

from __future__ import annotations

import sys
from pathlib import Path

from viewer_lod_fps import FRAMES, WINDOW, batch

from pixelview.bench.scenes import testdata_dir
from pixelview.gpu.context import GPU
from pixelview.chain.pipeline import Pipeline
from pixelview.scene.readers.load import load_scene
from pixelview.viewer.core import ViewerCore, ViewerOptions


def main(argv) -> None:
    default = testdata_dir() / "animated" / "lumberjack" / "lumberjack.glb"
    model = Path(argv[1]) if len(argv) > 1 and argv[1] else default
    batches = int(argv[2]) if len(argv) > 2 else 3
    gpu = GPU.headless()
    res = gpu.resources("viewer anim fps window")
    target = res.framebuffer([res.texture(WINDOW, 4)])
    pipe = Pipeline(gpu)
    core = ViewerCore(gpu, pipe, load_scene, ViewerOptions(window_size=WINDOW, model=str(model)))
    try:
        core.loader.wait()
        core.render(target, 1 / 60)
        core.apply(params=core.params.set("lighting", resolution="block").set("lod", mode="auto"))
        core.render(target, 1 / 60)
        pipe.scene.levels().wait()
        assert core.player.playing, "the model's clip does not play"
        best: dict = {}
        for _ in range(batches):          # playing and paused (the same frame, static) in turn
            for mode in ("playing", "paused"):
                core.player.playing = mode == "playing"
                t0 = core.player.time
                r = batch(gpu, core, target)
                assert (core.player.time != t0) == (mode == "playing"), "the clip's time"
                print(f"{mode}: {1e3 / r['wall_ms']:.1f} FPS, {r['wall_ms']:.1f} ms wall, "
                      f"{r['cpu_ms']:.1f} ms CPU, {r['triangles']:,} triangles", flush=True)
                if mode not in best or r["wall_ms"] < best[mode]["wall_ms"]:
                    best[mode] = r
        play, still = best["playing"], best["paused"]
        print(f"{model.name} '{core.player.names[core.player.clip]}', window "
              f"{WINDOW[0]}x{WINDOW[1]}, render size {core.frame.size}, fast path, lod auto, "
              f"best of {batches} batches of {FRAMES}; paused (static): "
              f"{1e3 / still['wall_ms']:.1f} FPS ({still['wall_ms']:.1f} ms)")
        print(f"FPS playing: {1e3 / play['wall_ms']:.1f} ({play['wall_ms']:.1f} ms wall, "
              f"{play['cpu_ms']:.1f} ms CPU a frame; goal >= 40)")
    finally:
        core.release()
        pipe.release()
        res.release()
        gpu.release()


if __name__ == "__main__":
    main(sys.argv)
