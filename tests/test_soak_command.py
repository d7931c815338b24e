"""The soak command (pixelview/testing/soak.py) in its short CI form: 45 s of the viewer's code
with a parameter change every frame, a model load every 10 frames (still, animated and broken
files), the followed copy of a model rewritten on disk every 150 frames. The hour-long run is
``python -m pixelview.testing.soak --minutes 60`` (figures in docs/robustness.md)."""

from __future__ import annotations

import pytest

from pixelview.testing.soak import soak


@pytest.mark.slow
def test_short_soak_keeps_gpu_bytes_flat_and_rss_bounded():
    rep = soak(45.0, load_every=10, touch_every=150, sample_every=3.0, say=lambda s: None)
    print(rep.summary())
    print(rep.table())
    assert len(rep.samples) >= 2, rep.summary()
    assert rep.loads > 10 and rep.refused > 0 and rep.animated_frames > 0, rep.summary()
    g0 = rep.samples[0][2]
    assert all(g == g0 for _, _, g, _ in rep.samples), rep.table()
    assert all(len(ups) == 1 for ups in rep.scene_bytes.values()), rep.scene_bytes
    # a short run still sees the allocator settle; the long run judges 5 %
    r0 = rep.samples[0][3]
    assert max(r for *_, r in rep.samples) <= 1.25 * r0, rep.table()
