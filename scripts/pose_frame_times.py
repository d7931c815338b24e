"""Paired frame times of the pose-as-a-value change (docs/animation.md, "The pose is a value"): the
bundled still scene and the lumberjack walk (a set_pose per frame), 320x240, median of 40 frames
after 5 warm-up. Run it with each checkout on the path: python scripts/pose_frame_times.py MODEL."""
import sys, time, statistics
from pixelview.gpu.context import GPU
from pixelview.chain.pipeline import Pipeline
from pixelview.scene.readers.load import load_scene
from pixelview.scene.default import load_default_scene
from pixelview.params import ChainParams
gpu = GPU.headless(); pipe = Pipeline(gpu)
p = ChainParams().set("output", size=(320, 240))
out = {}
for name, sc, anim in (("bundled still", load_default_scene(), False), ("lumberjack walk", load_scene(sys.argv[1]), True)):
    pipe.set_scene(sc)
    ts = []
    for k in range(45):
        t0 = time.perf_counter()
        if anim:
            pipe.set_pose(0, (k % 12) / 12.0)
        pipe.render(p).final_rgba8()
        ts.append(time.perf_counter() - t0)
    out[name] = statistics.median(ts[5:]) * 1000
print(" ".join(f"{k}: {v:.2f} ms" for k, v in out.items()))
