"""What the numbers were measured on: machine, OS, libraries, the OpenGL renderer and driver
strings, and the memory bandwidth this machine sustains (the floor of the chain's time)."""

from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def _version(mod: str) -> str:
    try:
        m = __import__(mod)
        return str(getattr(m, "__version__", "?"))
    except Exception:  # noqa: BLE001 - a missing optional package is reported as such
        return "not installed"


def machine_info(gpu) -> dict:
    """Machine, renderer and driver strings (the GL strings come from the context in use)."""
    try:
        cores_usable = len(os.sched_getaffinity(0))
    except AttributeError:
        cores_usable = os.cpu_count()
    try:
        import psutil  # heavy: psutil
        ram = psutil.virtual_memory().total
    except Exception:  # noqa: BLE001
        ram = None
    gl = gpu.info()
    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": cores_usable,
        "ram_bytes": ram,
        "os": platform.platform(),
        "python": sys.version.split()[0],
        "numpy": _version("numpy"),
        "moderngl": _version("moderngl"),
        "opencv": _version("cv2"),
        "gl_renderer": gl["renderer"],
        "gl_vendor": gl["vendor"],
        "gl_version": gl["version"],
        "gl_version_used": gl["used_version"],
        "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "(unset: llvmpipe uses every core)"),
        "opencv_threads": _cv_threads(),
    }


def _cv_threads():
    try:
        import cv2  # heavy: cv2
        return cv2.getNumThreads()
    except Exception:  # noqa: BLE001
        return None


def memory_bandwidth(mbytes: int = 256, repeats: int = 5) -> dict:
    """Sustained copy bandwidth of one thread (numpy ``copyto``), bytes read + written per
    second, best of ``repeats``; and of a fill (write only)."""
    n = mbytes * 1024 * 1024 // 8
    a = np.ones(n, np.float64)
    b = np.empty_like(a)
    np.copyto(b, a)
    best_copy = best_fill = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        np.copyto(b, a)
        best_copy = min(best_copy, time.perf_counter() - t)
        t = time.perf_counter()
        b.fill(2.0)
        best_fill = min(best_fill, time.perf_counter() - t)
    nbytes = a.nbytes
    return {"copy_GBps": round(2 * nbytes / best_copy / 1e9, 3),
            "fill_GBps": round(nbytes / best_fill / 1e9, 3), "buffer_MiB": mbytes}
