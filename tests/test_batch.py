"""Batches (issue 11 item 4-5; docs/sprites.md "Batches"): a folder of the shared test models
on two worker processes and on a Dask cluster of two worker processes (loopback only) gives
byte for byte the serial run's files; a failing model is reported and the rest go on."""

from __future__ import annotations

import time

import pytest

from loader_util import MODELS
from pixelview.testing.cli import run_cli

SHARED = ["CesiumMilkTruck.glb", "Box_Draco.glb", "bunny.ply", "Spider_ascii.stl",
          "featuretype.STL", "polygonfaces.obj"]
ARGS = ["--directions", "2", "--size", "16", "--pixel-size", "2", "--frames", "2",
        "--palette", "pico8", "--format", "png", "aseprite", "gif", "godot", "--buffers"]


def run(*args, timeout=300):
    return run_cli(*args, timeout=timeout)


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    d = tmp_path_factory.mktemp("models")
    for name in SHARED:
        (d / name).symlink_to(MODELS / name)
    (d / "broken.obj").write_text("v 1 2\nf 1 2 3\n")
    return d


def files(folder) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def serial(models, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "sheets"
    r = run("sprites", models, "-o", out, "--jobs", "1", *ARGS)
    return out, r


def test_serial_batch_reports_the_failure_and_goes_on(serial):
    out, r = serial
    assert r.returncode == 1, r.stderr
    errors = [ln for ln in r.stderr.splitlines() if "pixelview: error:" in ln]
    assert len(errors) == 1 and "broken.obj" in errors[0], r.stderr
    assert f"{len(SHARED) + 1}/{len(SHARED) + 1}" in r.stderr and "s left" in r.stderr
    assert "1 failed: broken.obj" in r.stdout and f"wrote {len(SHARED)} sheets" in r.stdout
    names = set(files(out))
    for m in SHARED:
        stem = m.rsplit(".", 1)[0]
        assert {f"{stem}.png", f"{stem}.json", f"{stem}.aseprite", f"{stem}.tres",
                f"{stem}.normal.png"} <= names, stem
    assert not any(n.startswith("broken") or ".part" in n for n in names)


def test_two_jobs_write_the_serial_bytes(models, serial, tmp_path):
    out = tmp_path / "sheets"
    r = run("sprites", models, "-o", out, "--jobs", "2", *ARGS)
    assert r.returncode == 1 and "broken.obj" in r.stderr and "2 jobs" in r.stdout, r.stderr
    a, b = files(serial[0]), files(out)
    assert a.keys() == b.keys()
    assert [k for k in a if a[k] != b[k]] == []


def test_dask_local_cluster_writes_the_serial_bytes(models, serial, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  silence_logs=40) as cluster:
        out = tmp_path / "sheets"
        r = run("sprites", models, "-o", out, "--scheduler", cluster.scheduler_address, *ARGS)
        assert r.returncode == 1 and "broken.obj" in r.stderr, r.stderr
        assert "Dask tcp://127.0.0.1" in r.stdout
    a, b = files(serial[0]), files(out)
    assert a.keys() == b.keys() and [k for k in a if a[k] != b[k]] == []


def test_a_dask_address_that_does_not_answer_is_a_quick_one_line_error(models, tmp_path):
    pytest.importorskip("distributed")
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))            # a port nobody listens on
    port = s.getsockname()[1]
    s.close()
    t0 = time.perf_counter()
    r = run("sprites", models, "-o", tmp_path / "x", "--scheduler", f"tcp://127.0.0.1:{port}",
            *ARGS, timeout=60)
    dt = time.perf_counter() - t0
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "no Dask scheduler answers at tcp://127.0.0.1" in lines[0]
    assert dt < 60                       # 5 s connect timeout; the loose bound of the guide
    assert not (tmp_path / "x").exists() or not list((tmp_path / "x").iterdir())


def test_load_limits_reach_the_worker_processes(tmp_path, cube_obj):
    d = tmp_path / "m"
    d.mkdir()
    for n in ("a", "b"):
        (d / f"{n}.obj").write_text(cube_obj)
    r = run("sprites", d, "-o", tmp_path / "out", "--jobs", "2", "--directions", "1",
            "--size", "8", "--max-triangles", "5")
    errors = [ln for ln in r.stderr.splitlines() if "pixelview: error:" in ln]
    assert r.returncode == 1 and len(errors) == 2, r.stderr
    assert all("over the limit of 5" in e and "--max-triangles" in e for e in errors)
