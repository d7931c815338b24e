"""``pixelview sprites FOLDER``: one sheet per model, on every core or on a Dask cluster
(docs/sprites.md, "Batches").

A job is everything one model needs (paths, the chain parameters as a dict, formats, scale,
trim), so it runs the same in this process, in a worker process (``--jobs N``: each worker owns
one headless GL context and one pipeline for its life) or on a Dask worker (``--scheduler``);
the output is byte for byte the serial run's. A failing model is reported and the others go
on; the caller exits non-zero when any failed.
"""

from __future__ import annotations

import atexit
import multiprocessing as mp
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from ..chain.pipeline import Pipeline
from ..errors import PixelviewError
from ..gpu.context import GPU
from ..params import ChainParams
from ..scene.readers.limits import LoadLimits
from .atlas import PAGE_PIXELS
from .render import sprite_model

CONNECT_TIMEOUT_S = 5


@dataclass(frozen=True)
class SpriteJob:
    model: str
    output: str
    params: dict                      # ChainParams.to_dict()
    formats: tuple = ("png",)
    scale: int = 1
    trim: bool = False
    gl_version: int | None = None
    limits: dict | None = None        # scene.limits.LoadLimits fields (the CLI's --max-* flags)
    page_pixels: int | None = None    # atlas page cap (--page-pixels; None: atlas.PAGE_PIXELS)


@dataclass
class JobResult:
    model: str
    written: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    error: str | None = None
    seconds: float = 0.0


class JobRunner:
    """Owns one headless GL context and one pipeline for the jobs run with it (made at the
    first job, released by ``release`` or at the end of a ``with`` block): a serial batch owns
    one for the batch, a worker process one for its life (``_init_worker``), a single job or a
    Dask task one for that model. No pipeline lives in a module global of the calling
    process (issue 25 item 2)."""

    def __init__(self) -> None:
        self.gpu = None
        self.pipe = None
        self._version = None

    def pipeline(self, gl_version):
        """The pipeline (made on first use; again for another ``gl_version``)."""
        if self.pipe is not None and self._version != gl_version:
            self.release()
        if self.pipe is None:
            self.gpu = GPU.headless(max_version=gl_version)
            self.pipe, self._version = Pipeline(self.gpu), gl_version
        return self.pipe

    def run(self, job: SpriteJob) -> JobResult:
        """One model to its sheet files; every failure becomes ``JobResult.error`` (one
        line)."""
        res = JobResult(model=job.model)
        t0 = time.perf_counter()
        try:
            load_limits = LoadLimits(**job.limits) if job.limits is not None else None
            pipe = self.pipeline(job.gl_version)
            pages = PAGE_PIXELS if job.page_pixels is None else job.page_pixels
            written = sprite_model(pipe, job.model, job.output,
                                   ChainParams.from_dict(job.params), job.scale, job.formats,
                                   job.trim, warn=res.warnings.append, limits=load_limits,
                                   page_pixels=pages)
            res.written = [str(w) for w in written]
        except PixelviewError as e:
            res.error = str(e)
        except OSError as e:
            where = f"{e.filename}: " if getattr(e, "filename", None) else ""
            res.error = f"{where}{e.strerror or e}"
        except Exception as e:  # noqa: BLE001 - reported, and the batch goes on
            res.error = f"internal error: {type(e).__name__}: {' '.join(str(e).split())}"
        res.seconds = time.perf_counter() - t0
        return res

    def release(self) -> None:
        if self.pipe is not None:
            self.pipe.release()
            self.gpu.release()
        self.gpu = self.pipe = self._version = None

    def __enter__(self) -> "JobRunner":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def run_job(job: SpriteJob) -> JobResult:
    """One model to its sheet files with a runner of its own (released after it): a single
    job, a Dask task (the job unit is a model: the context is made once per model)."""
    with JobRunner() as runner:
        return runner.run(job)


#: a worker process's runner (``run_processes``): made by the pool's initializer, the one hook
#: ``ProcessPoolExecutor`` gives a worker for its own state, and released when it exits; the
#: process that runs the batch never has one
_WORKER: JobRunner | None = None


def _worker_job(job: SpriteJob) -> JobResult:
    return _WORKER.run(job)


def _release_worker() -> None:
    try:
        _WORKER.release()
    except Exception:      # noqa: BLE001 - the process is ending
        pass


def _init_worker(threads: int) -> None:
    """A worker process: llvmpipe gets its share of the cores (unless the user chose), and
    the process's runner."""
    global _WORKER
    os.environ.setdefault("LP_NUM_THREADS", str(threads))
    _WORKER = JobRunner()
    atexit.register(_release_worker)


class Progress:
    """``[#####.....] 3/10 name  12 s left`` on stderr; errors on lines of their own."""

    def __init__(self, total: int, stream=None, width: int = 30) -> None:
        self.total, self.done, self.width = total, 0, width
        self.stream = stream or sys.stderr
        self.t0 = time.perf_counter()
        self.draw("")

    def eta(self) -> str:
        if self.done == 0:
            return ""
        left = (time.perf_counter() - self.t0) / self.done * (self.total - self.done)
        return f"{left:5.0f} s left"

    def draw(self, label: str) -> None:
        n = int(self.width * self.done / max(1, self.total))
        self.stream.write(f"\r[{'#' * n}{'.' * (self.width - n)}] {self.done}/{self.total} "
                          f"{label[:32]:32s} {self.eta()}")
        self.stream.flush()

    def step(self, res: JobResult) -> None:
        self.done += 1
        for w in res.warnings:
            self.stream.write(f"\rpixelview: warning: {w}\n")
        if res.error is not None:
            self.stream.write(f"\rpixelview: error: {Path(res.model).name}: {res.error}\n"
                              if not res.error.startswith(Path(res.model).name)
                              else f"\rpixelview: error: {res.error}\n")
        self.draw(Path(res.model).name)

    def finish(self) -> float:
        self.stream.write("\n")
        self.stream.flush()
        return time.perf_counter() - self.t0


def run_serial(jobs, on_result) -> list[JobResult]:
    out = []
    with JobRunner() as runner:        # one context and pipeline for the batch
        for job in jobs:
            res = runner.run(job)
            on_result(res)
            out.append(res)
    return out


def _size(path: str) -> int:
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


# imported once in the fork server, so the workers forked from it start without importing
# them again (about 3 s of CPU each, trimesh's most of it); no GL context exists there
PRELOAD = ["pixelview.sprites.batch", "pixelview.sprites.render", "pixelview.chain.pipeline",
           "pixelview.scene.readers.load", "pixelview.sprites.export.formats", "trimesh"]


def _context():
    """Worker processes forked from a clean server process that has the heavy modules
    imported (``forkserver``); ``spawn`` where there is no fork."""
    try:
        ctx = mp.get_context("forkserver")
    except ValueError:
        return mp.get_context("spawn")
    ctx.set_forkserver_preload(PRELOAD)
    return ctx


def run_processes(jobs, n: int, on_result) -> list[JobResult]:
    """``jobs`` on ``n`` worker processes (each its own GL context)."""
    threads = max(1, (os.cpu_count() or 1) // n)
    results = {}
    with ProcessPoolExecutor(max_workers=n, mp_context=_context(),
                             initializer=_init_worker, initargs=(threads,)) as pool:
        # the largest files first: the long jobs start early and the short ones fill the gaps
        order = sorted(range(len(jobs)), key=lambda i: -_size(jobs[i].model))
        futures = {pool.submit(_worker_job, jobs[i]): i for i in order}
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                res = fut.result()
            except Exception as e:  # noqa: BLE001 - a worker that died (killed, crashed)
                res = JobResult(model=jobs[i].model,
                                error=f"worker process failed: {type(e).__name__}: {e}")
            on_result(res)
            results[i] = res
    return [results[i] for i in range(len(jobs))]


def connect(address: str, timeout_s: float = CONNECT_TIMEOUT_S):
    """A Dask ``Client`` for the scheduler at ``address``, or PixelviewError within
    ``timeout_s`` seconds."""
    try:
        from distributed import Client  # optional: may be missing
    except ImportError:
        raise PixelviewError("--scheduler needs Dask: pip install 'pixelview[cluster]' "
                             "(dask, distributed)") from None
    try:
        return Client(address, timeout=f"{timeout_s}s")
    except (OSError, TimeoutError, ValueError) as e:
        raise PixelviewError(f"no Dask scheduler answers at {address} within {timeout_s:g} s "
                             f"({type(e).__name__}: {' '.join(str(e).split())[:160]})") from None


def run_dask(jobs, client, on_result) -> list[JobResult]:
    """``jobs`` on the Dask cluster of ``client`` (workers need pixelview and the same paths:
    a shared file system)."""
    from distributed import as_completed  # heavy: distributed

    try:
        futures = client.map(run_job, list(jobs), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        results = {}
        for fut in as_completed(futures):
            i = index[fut.key]
            try:
                res = fut.result()
            except Exception as e:  # noqa: BLE001 - a worker lost or a task that died
                res = JobResult(model=jobs[i].model,
                                error=f"Dask task failed: {type(e).__name__}: {e}")
            on_result(res)
            results[i] = res
        return [results[i] for i in range(len(jobs))]
    finally:
        client.close()


def run_batch(jobs, n_jobs: int = 1, scheduler: str | None = None,
              progress: bool = True) -> list[JobResult]:
    client = connect(scheduler) if scheduler else None      # fails before any output
    bar = Progress(len(jobs)) if progress else None
    on = bar.step if bar else (lambda res: None)
    try:
        if client is not None:
            return run_dask(jobs, client, on)
        if n_jobs > 1 and len(jobs) > 1:
            return run_processes(jobs, min(n_jobs, len(jobs)), on)
        return run_serial(jobs, on)
    finally:
        if bar:
            bar.elapsed = bar.finish()
