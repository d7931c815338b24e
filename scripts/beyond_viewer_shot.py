"""The viewer screenshot of docs/beyond.md: the real viewer in a private Xvfb with a preset of
the issue-6 features, the 'pixelate', 'dither', 'camera' and 'sprites' groups opened by clicks
(xdotool), the window cut from an X screenshot (ImageMagick ``import -window root``).

    .venv/bin/python scripts/beyond_viewer_shot.py docs/images/viewer_beyond.png [CLICK_Y...]
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

from pixelview.testing import xvfb  # noqa: E402

from pixelview.params import ChainParams  # noqa: E402
from pixelview.presets import save_preset  # noqa: E402


def main(out: str, clicks: list[int]) -> int:
    params = (ChainParams().set("camera", projection="orthographic", snap=True, distance=0.8)
              .set("dither", palette="pico8", anchor="surface")
              .set("pixelate", geometry_outline=True, highlight=0.4).set("edge", source="none"))
    server = xvfb.Xvfb(size=(1280, 1440))
    try:
        with tempfile.TemporaryDirectory() as tmp:
            save_preset(Path(tmp) / "beyond.json", params)
            v = xvfb.ViewerProcess(server.display, Path(tmp), "--preset",
                                   str(Path(tmp) / "beyond.json"), window_size=(1280, 1440))
            try:
                v.find_window()
                v.wait(lambda s: s["model"] is not None, 60, "the bundled scene")
                for y in clicks:              # collapsing headers, bottom first
                    xvfb.xdotool(server.display, "mousemove", 60, y)
                    v.wait_frames(3)
                    xvfb.xdotool(server.display, "click", "1")
                    v.wait_frames(3)
                xvfb.xdotool(server.display, "mousemove", 1279, 1439)
                time.sleep(4.0)
                v.wait_frames(5)
                x, y, w, h = v.geometry()
                xvfb.grab_screen(server.display).crop((x, y, x + w, y + h)).save(out)
            finally:
                v.stop()
    finally:
        server.stop()
    print("wrote", out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1], [int(a) for a in sys.argv[2:]]))
