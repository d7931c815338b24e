"""Soak: 2,000 frames of the viewer's own code (ViewerCore: chain, panel, overlay, ImGui
renderer) with a parameter change every frame, stage switches, resizes and 20 model loads
(half of them failing). GPU memory and RSS must stay flat.

"Flat" here: after a warm-up of 400 frames (which has seen every kind of change once), the GPU
bytes tracked by ``gpu.tracker`` and the number of live GPU objects, sampled every 100 frames at
the base size, never differ from the first sample; RSS never exceeds the first sample by more
than 5 %. Headless (EGL) rather than a window, for speed; the window runs the same ViewerCore.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from pixelview.viewer.core import rss_bytes

FRAMES = 2000
WARMUP = 400
LOADS = 20
BASE = (480, 300)

CHANGES = (  # (stage, field, values to draw from)
    ("lighting", "N", lambda r: float(r.uniform(0, 4))),
    ("lighting", "M", lambda r: float(r.uniform(0, 1))),
    ("lighting", "beta", lambda r: float(r.uniform(1, 256))),
    ("lighting", "lights", lambda r: int(r.integers(1, 9))),
    ("pixelate", "pixel_size", lambda r: int(r.integers(1, 17))),
    ("pixelate", "outline", lambda r: bool(r.integers(0, 2))),
    ("dither", "dither_size", lambda r: int(r.integers(1, 5))),
    ("dither", "levels", lambda r: int(r.integers(2, 17))),
    ("camera", "yaw", lambda r: float(r.uniform(-180, 180))),
    ("camera", "distance", lambda r: float(r.uniform(0.5, 3))),
)


@pytest.mark.slow
def test_soak_memory_stays_flat(headless_viewer, tmp_path, cube_obj):
    v = headless_viewer(size=BASE, screenshot_dir=str(tmp_path / "shots"))
    models = []
    for i in range(LOADS):
        if i % 2 == 0:
            p = tmp_path / f"model{i}.obj"
            p.write_text(cube_obj)
        else:
            p = tmp_path / f"broken{i}.glb"
            p.write_bytes(b"glTF\x02\x00\x00\x00" + bytes(range(40)))
        models.append(p)
    load_at = {60 + i * ((FRAMES - 100) // LOADS): p for i, p in enumerate(models)}
    rng = np.random.default_rng(7)
    base = v.core.params
    samples, loaded, errors = [], [], []
    t0 = time.perf_counter()
    for n in range(1, FRAMES + 1):
        stage, name, draw = CHANGES[n % len(CHANGES)]
        v.core.apply(params=v.core.params.set(stage, **{name: draw(rng)}))
        if n % 37 == 0:
            v.core.apply(stage=v.chain.stage_names[(n // 37) % len(v.chain.stage_names)])
        if n % 150 == 75:  # a smaller 'window', then back to the base size
            v.core.resize((400, 260), (400, 260))
        elif n % 150 == 80:
            v.core.resize(BASE, BASE)
        if n in load_at:
            v.core.open(load_at[n])
            v.core.loader.wait()
        before = v.core.model, v.core.error
        v.frame()
        if (v.core.model, v.core.error) != before:
            (loaded if v.core.model != before[0] else errors).append(n)
        if n % 100 == 0 and n >= WARMUP:
            # GPU memory follows the parameters (the chain frees what a frame does not use), so
            # every sample is taken on one frame of the same base parameters and stage
            assert v.core.fb_size == BASE
            current, stage = v.core.params, v.core.stage
            v.core.apply(params=base, stage="final")
            v.frame()
            samples.append((n, v.gpu.tracker.bytes, v.gpu.tracker.count, rss_bytes()))
            v.core.apply(params=current, stage=stage)
    seconds = time.perf_counter() - t0

    assert v.core.stats.frames == FRAMES + len(samples)
    assert len(loaded) == LOADS // 2 and len(errors) == LOADS // 2, (loaded, errors)
    assert v.core.model == str(models[-2])  # the last good one; the failures kept it
    _, gpu0, count0, rss0 = samples[0]
    table = "\n".join(f"frame {n}: gpu {g} B, {c} objects, rss {r / 2**20:.1f} MiB"
                      for n, g, c, r in samples)
    print(f"{FRAMES} frames in {seconds:.1f} s\n{table}")
    assert all(g == gpu0 and c == count0 for _, g, c, _ in samples), table
    assert max(r for *_, r in samples) <= rss0 * 1.05, table
