"""Zip the Blender add-on for Edit > Preferences > Add-ons > Install: ``pixelview_addon/`` and
its .py files (no caches), so the zip installs as the add-on ``pixelview_addon``.

    python blender/zip_addon.py dist/pixelview_addon.zip      (make blender-addon)
"""

from __future__ import annotations

import sys
import zipfile
from pathlib import Path

ADDON = Path(__file__).resolve().parent / "pixelview_addon"


def make_zip(out) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(ADDON.glob("*.py")):
            z.write(f, f"{ADDON.name}/{f.name}")
    return out


if __name__ == "__main__":
    print(f"wrote {make_zip(sys.argv[1] if len(sys.argv) > 1 else 'dist/pixelview_addon.zip')}")
