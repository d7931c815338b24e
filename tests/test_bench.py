"""`pixelview bench --quick`: the benchmark's code path end to end into a temporary folder. Checks
the report's structure and its correctness fields (errors against the float64 reference), never
its times."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from pixelview.bench import command as bench
from pixelview.bench import cases, plots

from tolerances import TOLERANCES

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    res = bench.run(["--quick", "--out", str(out), "-q"])
    return out, res


def test_writes_the_report_the_json_and_the_plots(quick):
    out, res = quick
    md = (out / "benchmarks.md").read_text(encoding="utf-8")
    data = json.loads((out / "bench" / "bench.json").read_text(encoding="utf-8"))
    assert data["command"].startswith("pixelview bench --quick")
    assert data["command"] in md
    m = data["machine"]
    for key in ("cpu", "cores", "gl_renderer", "gl_vendor", "gl_version", "python", "numpy"):
        assert m[key], key
    assert m["gl_renderer"] in md and m["gl_version"] in md
    for title in ("## Goals", "## Per pass and total", "## Table 2", "## Table 1", "## Memory",
                  "## Speed against error", "## Side by side", "## Scaling"):
        assert title in md, title
    if plots.available():
        assert set(data["plots"]) >= {"passes.png", "lights.png", "triangles.png", "memory.png",
                                      "speed_error.png", "opencv.png", "scaling.png"}
        for name in data["plots"]:
            assert (out / "bench" / name).stat().st_size > 1000
            assert f"bench/{name}" in md


def _timing_fields(t):
    for k in ("median_ms", "iqr_ms", "cpu_median_ms", "frames", "load_before", "load_after"):
        assert k in t, k
    assert t["frames"] == len(t["wall_ms"]) > 0


def test_every_row_has_its_timing_memory_and_passes(quick):
    _, res = quick
    cs = res["cases"]
    rows = res["passes"]
    assert {(tuple(r["size"]), r["P"]) for r in rows if not r.get("close_up")} >= \
        {(tuple(s), P) for s in cs["resolutions"] for P in cs["pixel_sizes"]}
    for r in rows + res["lights"] + res["triangles"]:
        _timing_fields(r["total"])
        assert r["gpu_bytes"] > 0 and r["passes"]
        assert {"gbuffer", "lighting", "dither", "final"} <= set(r["passes"])
        assert 0 < r["coverage"] <= 1
    assert [r["lights"] for r in res["lights"] if r["path"] == "paper"] == list(cs["lights"])
    for r in res["lights"]:
        assert r["paper_gpu_ms"] == cases.PAPER_TABLE2[r["lights"]][1]
    for r in res["triangles"]:
        assert r["bin"] is not None and r["paper_gpu_ms"] == cases.PAPER_TABLE1[tuple(r["bin"])][2]


def test_the_exact_path_agrees_with_the_float64_reference(quick):
    _, res = quick
    rows = {r["knob"]: r for r in res["accuracy"]["rows"]}
    ex = rows["exact (paper path)"]["errors"]
    tol = TOLERANCES["edges"][1]
    assert ex["edge_mismatch"] <= tol
    assert ex["outline_mismatch"] <= 0.01
    assert ex["outline_near_precision"] >= 0.99 and ex["outline_near_recall"] >= 0.99
    assert ex["identical"] or ex["psnr_db"] >= 40
    assert abs(ex["subpixel_bias_px"]) <= 1e-3 and ex["subpixel_mae_px"] <= 1e-3
    gl33 = rows["GL 3.3 path (exact growth)"]["errors"]
    assert gl33["edge_mismatch"] <= tol
    for name in cases.QUICK_KNOBS:
        e = rows[name]["errors"]
        for k in ("psnr_db", "max_abs", "pixels_differing", "edge_mismatch",
                  "outline_mismatch", "subpixel_bias_px"):
            assert k in e, (name, k)
        _timing_fields(rows[name]["total"])
    # approximations are measurably approximate
    assert rows["edges at block res"]["errors"]["edge_mismatch"] is None
    assert rows["fast path (lighting at block res)"]["errors"]["outline_mismatch"] > 0
    assert rows["hysteresis cap 8"]["errors"]["edge_mismatch"] > 0


def test_the_side_by_side_chains_ran_on_the_same_frames(quick):
    _, res = quick
    cv = res["opencv"]
    for k in ("gpu_post_chain", "gpu_stylize_with_upload", "opencv_post_chain",
              "numpy_reference", "gpu_full_render"):
        assert cv[k]["n"] > 0 and cv[k]["median_ms"] > 0
    assert len(cv["agreement"]) == len(cv["yaws"]) == res["cases"]["opencv_frames"]
    for a in cv["agreement"]:
        g = a["gpu_vs_reference"]
        assert g["identical"] or g["psnr_db"] >= 40
        assert a["gpu_edge_mismatch"] <= TOLERANCES["edges"][1]
        assert a["opencv_edge_mismatch"] < 0.5       # a different Canny input, same edges mostly
    assert set(cv["ratios"]) == {"opencv_over_gpu", "reference_over_gpu", "reference_over_opencv"}


def test_goals_and_scaling_are_reported(quick):
    _, res = quick
    names = " ".join(g["goal"] for g in res["goals"])
    for part in ("full chain", "100 lights" if 100 in res["cases"]["lights"] else "",
                 "OpenCV", "hysteresis"):
        assert part in names
    for g in res["goals"]:
        assert isinstance(g["met"], bool) and g["off_by"] > 0
    sc = res["scaling"]
    assert sc["bandwidth"]["copy_GBps"] > 0
    assert {"paper_ms_per_megapixel", "fast_ms_per_light"} <= set(sc["fits"])
    assert all(f["bytes"] > 0 and f["floor_ms"] > 0 for f in sc["floors"])
    assert any(k.startswith("paper_gpu_bytes_per_pixel") for k in sc["memory_fits"])


def test_the_report_names_the_command_that_made_it(quick):
    out, res = quick
    md = (out / "benchmarks.md").read_text(encoding="utf-8")
    assert f"command: `{res['command']}`" in md


def test_a_quick_run_without_out_never_writes_into_docs(tmp_path, monkeypatch):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile
    monkeypatch.setattr(tempfile, "tempdir", None)      # re-read TMPDIR
    quick_dir = bench.out_dir(bench.build_parser().parse_args(["--quick"]))
    assert quick_dir.parent == tmp_path and quick_dir.name.startswith("pixelview-bench-quick")
    assert bench.out_dir(bench.build_parser().parse_args([])) == bench.Path("docs")
    explicit = bench.out_dir(bench.build_parser().parse_args(["--quick", "--out", "docs"]))
    assert explicit == bench.Path("docs")


def test_the_sprite_section_reports_frame_time_and_batch_rates(quick):
    out, res = quick
    s = res["sprites"]
    assert s["frame"]["ms_per_frame"] > 0 and s["frame"]["frames"] >= 2
    from pixelview.bench.scenes import testdata_dir
    if testdata_dir() is None:
        pytest.skip("the batch rows need the shared test models (../shared/testdata)")
    bt = s["batch"]
    assert {r["jobs"] for r in bt["runs"]} == {1, 2} and all(r["ok"] for r in bt["runs"])
    assert bt["models_per_minute"]["1"] > 0 and bt["speedup"] > 0
    md = (out / "benchmarks.md").read_text()
    assert "## Sprites (issue 11)" in md and "models / minute" in md


def test_the_only_used_work_rows_have_the_same_bytes_both_ways(quick):
    """Issue 13: the skip's frame against every pixel's, each stage byte-identical."""
    out, res = quick
    (row,) = res["unused"]
    assert row["identical"] is True
    assert "coverage" in row["passes_on"] and "coverage" not in row["passes_off"]
    md = (out / "benchmarks.md").read_text(encoding="utf-8")
    assert "## Only used work (issue 13)" in md


def test_the_package_imports_none_of_its_sections():
    """``python -m pixelview.bench.art`` (and the other sections run as modules) must not be
    imported by the package first: runpy then warns on stderr ("found in sys.modules after
    import of package 'pixelview.bench'")."""
    code = ("import sys, pixelview.bench; "
            "print(sorted(m for m in sys.modules if m.startswith('pixelview.bench.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]", out.stdout
