"""``pixelview bench gpu --quick`` (issue 21 item 4) on llvmpipe: a correctness run of the GPU
benchmark. The test reads the report's contents (device, driver, the two kinds of time, the
paper's anchor rows), never its times."""

from __future__ import annotations

import json
import math

from pixelview.testing.cli import run_cli


def test_the_gpu_benchmark_writes_its_report_with_device_times_and_anchors(tmp_path):
    r = run_cli("bench", "gpu", "--quick", "--out", tmp_path / "gpu", timeout=300)
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "gpu" / "gpu.json").read_text())
    assert res["device"] and res["device"] == res["machine"]["gl_renderer"]
    assert res["machine"]["gl_version"] in res["driver"]
    assert set(res["times"]) == {"wall_ms", "gpu_ms"} and "timer query" in res["times"]["gpu_ms"]
    rows = {(row["path"], row["lights"]): row for row in res["rows"]}
    assert set(rows) == {(p, n) for p in ("paper", "fast") for n in (1, 100)}
    assert rows["paper", 1]["paper_gpu_ms"] == 14.88 and rows["paper", 100]["paper_gpu_ms"] == 80.21
    for row in rows.values():
        assert row["frames"] == 2 and len(row["gpu_ms_all"]) == 2
        for k in ("wall_ms", "gpu_ms"):
            assert math.isfinite(row[k]) and row[k] > 0, (k, row)
    md = (tmp_path / "gpu" / "gpu.md").read_text()
    assert res["device"] in md and "14.88" in md and "80.21" in md and "timer query" in md
    assert str(tmp_path / "gpu") in r.stdout


def test_the_sprite_rows_bake_the_lumberjack_both_ways(gpu):
    """The full run's sprite rows (not in --quick): the same frames both ways."""
    import time

    from pixelview.bench import gpu as bench_gpu

    with gpu.activate():
        rows = bench_gpu.sprite_rows(gpu, time.perf_counter() + 600)
    assert [r["mode"] for r in rows] == ["frame by frame", "atlas pages"]
    assert rows[0]["frames"] == rows[1]["frames"] > 0
    assert all(r["frames_per_s"] > 0 for r in rows)
