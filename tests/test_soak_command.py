"""The soak command (pixelview/testing/soak.py) in its short CI form: 45 s of the viewer's code
with a parameter change every frame, a model load every 30 frames (still, animated and broken
files), the followed copy of a model rewritten on disk once it is shown and its watch runs (the next
load waits for the reload, so every save is judged). The hour-long run is
``python -m pixelview.testing.soak --minutes 60`` (figures in docs/robustness.md).

45 s is too short for RSS to show a leak of a few hundred bytes a frame (the hour did: 1.2 MiB
a minute); the Python heap shows it at once: a moderngl object left unreleased each frame is
blocks that stay, one or more a frame, where the fixed code keeps well under one."""

from __future__ import annotations

import pytest

from pixelview.testing.soak import soak


@pytest.mark.slow
def test_short_soak_keeps_gpu_bytes_flat_and_rss_bounded():
    # 45 s, and on until 3 samples follow the warm-up (a busy machine's warm-up alone can
    # take longer than 45 s); at most 10 minutes
    rep = soak(45.0, load_every=30, touch_every=90, touch_at=5, sample_every=3.0,
               say=lambda s: None, min_samples=3, max_seconds=600.0)
    print(rep.summary())
    print(rep.table())
    assert len(rep.samples) >= 3, rep.summary()
    assert rep.loads > 10 and rep.refused > 0 and rep.animated_frames > 0, rep.summary()
    assert rep.saves > 0 and rep.unseen_saves == 0, rep.summary()
    assert rep.reloads >= rep.saves, rep.summary()
    assert rep.heap_per_frame < 1.0, rep.table()
    g0 = rep.samples[0][2]
    assert all(s[2] == g0 for s in rep.samples), rep.table()
    assert all(len(ups) == 1 for ups in rep.scene_bytes.values()), rep.scene_bytes
    # a short run still sees the allocator settle; the long run judges 5 %
    r0 = rep.samples[0][-1]
    assert max(r for *_, r in rep.samples) <= 1.25 * r0, rep.table()
