"""What the viewer asks of the machine it runs on: the renderer kind, its own memory."""

from __future__ import annotations

import os


def is_software_renderer(gpu) -> bool:
    """True on a CPU rasteriser (Mesa llvmpipe / softpipe, SwiftShader)."""
    name = gpu.info().get("renderer", "").lower()
    return any(k in name for k in ("llvmpipe", "softpipe", "swiftshader", "software"))


def rss_bytes() -> int:
    """Resident set size of this process (psutil where installed, else /proc)."""
    try:
        import psutil     # optional: not a dependency
    except ImportError:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    return int(psutil.Process().memory_info().rss)
