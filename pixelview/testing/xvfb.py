"""Window-test helpers: an X display (a private Xvfb when DISPLAY is unset), the viewer as a
subprocess, X screenshots, xdotool input, and a real XDND file drop.

The XDND drop (``xdnd_drop``) is a minimal drag source written on pyglet's ctypes Xlib
bindings: it owns ``XdndSelection``, sends ``XdndEnter`` / ``XdndPosition`` / ``XdndDrop`` to the
target window as a file manager would, answers the target's ``SelectionRequest`` with a
``text/uri-list``, so the viewer's pyglet window receives the drop through its own XDND code and
dispatches ``on_file_drop`` exactly as for a drop from a desktop. It runs in a subprocess
(``python -m pixelview.testing.xvfb drop WINDOW_ID X Y PATH...``) so the test process loads no
X library. It installs nothing: the X tools come from ``scripts/setup-system`` (make, CI).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from ctypes import POINTER, byref, c_ubyte, c_ulong, cast, create_string_buffer
from pathlib import Path

from pixelview.viewer.options import STATE_EVERY  # frames between two state-file writes
SCREEN = (1280, 800)


class NoDisplay(Exception):
    """No X display can be had here (the tests skip)."""


class Xvfb:
    """A private X server; ``display`` is its name (":N")."""

    def __init__(self, size=SCREEN) -> None:
        exe = shutil.which("Xvfb")
        if exe is None:     # installing system packages is make's and CI's job, not a test's
            raise NoDisplay("Xvfb is not installed (scripts/setup-system, run by 'make test', "
                            "installs it with xdotool and ImageMagick)")
        r, w = os.pipe()
        self.proc = subprocess.Popen(
            [exe, "-displayfd", str(w), "-screen", "0", f"{size[0]}x{size[1]}x24",
             "-nolisten", "tcp", "-noreset"], pass_fds=(w,), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL)
        os.close(w)
        with os.fdopen(r) as f:
            num = f.readline().strip()
        if not num:
            self.proc.kill()
            raise NoDisplay("Xvfb did not start")
        self.display = f":{num}"

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()


def env_for(display: str) -> dict:
    env = dict(os.environ, DISPLAY=display, PYTHONUNBUFFERED="1")
    env.pop("WAYLAND_DISPLAY", None)
    return env


def xdotool(display: str, *args) -> str:
    out = subprocess.run(["xdotool", *map(str, args)], env=env_for(display), check=True,
                         capture_output=True, text=True, timeout=30)
    return out.stdout.strip()


def grab_screen(display: str):
    """The whole X screen, captured by ImageMagick's ``import`` (not the app's framebuffer)."""
    from PIL import Image  # heavy: PIL

    png = subprocess.run(["import", "-window", "root", "png:-"], env=env_for(display),
                         check=True, capture_output=True, timeout=60).stdout
    return Image.open(io.BytesIO(png)).convert("RGB")


class ViewerProcess:
    """``python -m pixelview.viewer`` on a display, with its state file."""

    def __init__(self, display: str, tmp: Path, *args: str, window_size=(1024, 640)) -> None:
        self.display, self.tmp = display, Path(tmp)
        self.state_path = self.tmp / "state.json"
        self.shots = self.tmp / "shots"
        self.log_path = self.tmp / "viewer.log"
        cmd = [sys.executable, "-m", "pixelview.viewer", "--state-file",
               str(self.state_path), "--screenshot-dir", str(self.shots), "--window-size",
               f"{window_size[0]}x{window_size[1]}", *args]
        self._log = open(self.log_path, "w")
        self.proc = subprocess.Popen(cmd, cwd=str(self.tmp), env=env_for(display),
                                     stdout=self._log, stderr=subprocess.STDOUT)
        self.window = None

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")

    def state(self) -> dict | None:
        try:
            return json.loads(self.state_path.read_text())
        except (OSError, ValueError):
            return None

    def wait(self, pred, timeout: float = 60.0, what: str = "state") -> dict:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise AssertionError(f"viewer exited ({self.proc.returncode}):\n{self.log()}")
            s = self.state()
            if s is not None and pred(s):
                return s
            time.sleep(0.1)
        raise AssertionError(f"timed out waiting for {what}; last state "
                             f"{ {k: v for k, v in (self.state() or {}).items() if k not in ('params', 'widgets')} }"
                             f"\nlog:\n{self.log()}")

    def wait_frames(self, n: int, timeout: float = 60.0) -> dict:
        """The state after at least ``n`` frames more have run. The file is written every
        ``STATE_EVERY`` frames, so the frame count read now may be that many frames old."""
        start = (self.state() or {}).get("frames", 0) + STATE_EVERY
        return self.wait(lambda s: s["frames"] >= start + n, timeout, f"{n} frames")

    def find_window(self) -> str:
        self.wait(lambda s: s["frames"] >= 3, 90, "the first frames")
        self.window = xdotool(self.display, "search", "--sync", "--onlyvisible", "--name",
                              "^pixelview$").split()[0]
        return self.window

    def geometry(self) -> tuple[int, int, int, int]:
        out = xdotool(self.display, "getwindowgeometry", "--shell", self.window)
        v = dict(line.split("=", 1) for line in out.splitlines())
        return int(v["X"]), int(v["Y"]), int(v["WIDTH"]), int(v["HEIGHT"])

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self._log.close()


def xdnd_drop(display: str, window: str, x: int, y: int, paths, timeout: float = 20.0) -> str:
    """Drop ``paths`` on ``window`` at root coordinates (x, y) through XDND; returns the
    helper's log (it says which messages went each way)."""
    out = subprocess.run([sys.executable, __file__, "drop", str(window), str(x), str(y),
                          *map(str, paths)], env=env_for(display), capture_output=True,
                         text=True, timeout=timeout + 10)
    if out.returncode != 0:
        raise AssertionError(f"XDND drop failed ({out.returncode}):\n{out.stdout}{out.stderr}")
    return out.stdout


def _xdnd_source(target: int, x: int, y: int, paths, timeout: float = 15.0) -> None:
    """The drag source (runs in the helper subprocess)."""
    from pyglet.libs.x11 import xlib  # heavy: pyglet

    dpy = xlib.XOpenDisplay(None)
    if not dpy:
        raise SystemExit("cannot open the display")
    atom = {n: xlib.XInternAtom(dpy, n.encode(), False) for n in (
        "XdndAware", "XdndEnter", "XdndPosition", "XdndStatus", "XdndDrop", "XdndFinished",
        "XdndSelection", "XdndTypeList", "XdndActionCopy", "text/uri-list")}
    root = xlib.XDefaultRootWindow(dpy)
    src = xlib.XCreateSimpleWindow(dpy, root, 0, 0, 1, 1, 0, 0, 0)
    xlib.XSetSelectionOwner(dpy, atom["XdndSelection"], src, xlib.CurrentTime)
    types = (c_ulong * 1)(atom["text/uri-list"])
    xlib.XChangeProperty(dpy, src, atom["XdndTypeList"], 4, 32, xlib.PropModeReplace,  # 4 = XA_ATOM
                         cast(types, POINTER(c_ubyte)), 1)
    uri = "".join("file://" + os.path.abspath(p) + "\r\n" for p in paths).encode()

    def send(kind: str, l0, l1=0, l2=0, l3=0, l4=0) -> None:
        e = xlib.XEvent()
        e.xclient.type = xlib.ClientMessage
        e.xclient.display = dpy
        e.xclient.window = target
        e.xclient.message_type = atom[kind]
        e.xclient.format = 32
        for i, v in enumerate((l0, l1, l2, l3, l4)):
            e.xclient.data.l[i] = v
        xlib.XSendEvent(dpy, target, False, xlib.NoEventMask, byref(e))
        xlib.XFlush(dpy)
        print(f"sent {kind}", flush=True)

    def next_event(deadline: float):
        e = xlib.XEvent()
        while time.monotonic() < deadline:
            if xlib.XPending(dpy):
                xlib.XNextEvent(dpy, byref(e))
                return e
            time.sleep(0.005)
        return None

    version = 5
    send("XdndEnter", src, (version << 24) | 1)  # bit 0: the types are in XdndTypeList
    send("XdndPosition", src, 0, (x << 16) | y, xlib.CurrentTime, atom["XdndActionCopy"])
    deadline = time.monotonic() + timeout
    accepted = False
    while not accepted:
        e = next_event(deadline)
        if e is None:
            raise SystemExit("no XdndStatus from the target")
        if e.type == xlib.ClientMessage and e.xclient.message_type == atom["XdndStatus"]:
            accepted = bool(e.xclient.data.l[1] & 1)
            print(f"got XdndStatus accept={accepted}", flush=True)
            if not accepted:
                raise SystemExit("the target refused the drop")
    send("XdndDrop", src, 0, xlib.CurrentTime)
    while True:
        e = next_event(deadline)
        if e is None:
            raise SystemExit("no SelectionRequest from the target")
        if e.type == xlib.SelectionRequest:
            r = e.xselectionrequest
            buf = create_string_buffer(uri, len(uri))
            xlib.XChangeProperty(dpy, r.requestor, r.property, r.target, 8, xlib.PropModeReplace,
                                 cast(buf, POINTER(c_ubyte)), len(uri))
            n = xlib.XEvent()
            n.xselection.type = xlib.SelectionNotify
            n.xselection.display = dpy
            n.xselection.requestor = r.requestor
            n.xselection.selection = r.selection
            n.xselection.target = r.target
            n.xselection.property = r.property
            n.xselection.time = r.time
            xlib.XSendEvent(dpy, r.requestor, False, xlib.NoEventMask, byref(n))
            xlib.XFlush(dpy)
            print(f"answered SelectionRequest with {uri!r}", flush=True)
            break
    xlib.XSync(dpy, False)
    time.sleep(0.2)
    xlib.XDestroyWindow(dpy, src)
    xlib.XCloseDisplay(dpy)


def docs_screenshot(out: str, model: str | None = None) -> None:
    """Regenerate docs/images/viewer.png: the viewer on a private Xvfb, a model dropped on it
    through XDND, the window cut from an X screenshot of the whole screen."""
    server = Xvfb()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            v = ViewerProcess(server.display, Path(tmp), window_size=(1280, 720))
            try:
                v.find_window()
                if model:
                    xdnd_drop(server.display, v.window, 800, 400, [model])
                want = str(Path(model).resolve()) if model else None
                v.wait(lambda s: s["model"] is not None and (want is None or
                                                             str(Path(s["model"]).resolve()) == want),
                       90, "the model")
                xdotool(server.display, "mousemove", 1279, 799)
                time.sleep(5.0)  # the load message fades, the frame-time plot fills
                v.wait_frames(5)
                x, y, w, h = v.geometry()
                grab_screen(server.display).crop((x, y, x + w, y + h)).save(out)
            finally:
                v.stop()
    finally:
        server.stop()


if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "drop":
    _xdnd_source(int(sys.argv[2], 0), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5:])
elif __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "docs-screenshot":
    docs_screenshot(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else None)
