"""Hours of use: the viewer's own code (``ViewerCore``: chain, panel, overlay, ImGui renderer,
loader, animation player, file watching) run for a fixed time, headless, with GPU bytes and RSS
sampled.

    python -m pixelview.testing.soak --minutes 60        # the long run (docs/robustness.md)
    python -m pixelview.testing.soak --seconds 45        # CI: tests/test_soak_command.py

Every frame changes a parameter (lighting, pixelation, dither, camera), every 37th switches the
stage shown, every 150th shrinks and restores the 'window'. Every ``--load-every`` frames a
model is opened from a rotation of real files: still models, animated ones (skins, morphs,
node animation: the player runs them), broken ones (refused: the model stays). With watch on,
the followed copy of a model is rewritten on disk every ``--touch-every`` frames, so the viewer
reloads it as an artist's save would.

Verdict (exit 0 when all hold): the GPU bytes of everything but the scene upload (chain,
UI), sampled on one frame of the base parameters, are identical at every sample after the
warm-up; each model's scene upload costs the same bytes at every load; the Python heap (blocks
alive after a collection, ``sys.getallocatedblocks``; moderngl's native objects are among them)
grows by less than one block a frame between the medians of the first and last third of the
samples (a leak of one object a frame fails it, also in CI's short run); the RSS after
``malloc_trim``: the median of the last third of the samples within 5 % of the first third's
(a trend, not glibc's ups and downs of tens of MiB after a large model), no sample above
1.15 x that.
"""

from __future__ import annotations

import argparse
import ctypes
import gc
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..viewer.core import rss_bytes
from .headless_viewer import HeadlessViewer
from .testdata import models_dir

MODELS = models_dir()
ROTATION = ("BoxTextured-glTF/BoxTextured.gltf", "animated/RiggedSimple/RiggedSimple.glb",
            "validator/invalid_magic.glb", "spot.obj", "animated/AnimatedMorphCube/"
            "AnimatedMorphCube.gltf", "CesiumMilkTruck.glb", "MissingBin/BoxTextured.gltf",
            "animated/simple_skin/simple_skin.gltf", "bunny.ply", "BoxWithInfinites.glb")
WATCHED = "tinyobjloader/cornell_box.obj"
BASE = (320, 200)
#: rotations of the models before the first sample: the first sees every model, shader variant
#: and texture size once; Python's caches (first code paths, the panel's widgets for each
#: model) still fill in the second
WARMUP_ROTATIONS = 2
CHANGES = (
    ("lighting", "N", lambda r: float(r.uniform(0, 4))),
    ("lighting", "beta", lambda r: float(r.uniform(1, 256))),
    ("lighting", "lights", lambda r: int(r.integers(1, 9))),
    ("pixelate", "pixel_size", lambda r: int(r.integers(1, 13))),
    ("pixelate", "outline", lambda r: bool(r.integers(0, 2))),
    ("dither", "levels", lambda r: int(r.integers(2, 17))),
    ("dither", "palette", lambda r: str(r.choice(["", "pico8", "gameboy"]))),
    ("camera", "yaw", lambda r: float(r.uniform(-180, 180))),
    ("camera", "distance", lambda r: float(r.uniform(0.5, 3))),
)


@dataclass
class Report:
    seconds: float = 0.0
    frames: int = 0
    loads: int = 0
    refused: int = 0
    reloads: int = 0
    saves: int = 0                                # rewrites of the followed file
    unseen_saves: int = 0                         # of those, not reloaded within SAVE_WAIT_S
    animated_frames: int = 0
    samples: list = field(default_factory=list)  # (seconds, frame, ui+chain bytes, blocks, rss)
    scene_bytes: dict = field(default_factory=dict)  # model -> bytes of each upload
    problems: list = field(default_factory=list)

    @property
    def heap_per_frame(self) -> float:
        """Python blocks alive after a collection: growth per frame from the median of the
        first third of the samples to the last third's."""
        third = max(1, len(self.samples) // 3)
        first, last = self.samples[:third], self.samples[-third:]
        frames = float(np.median([s[1] for s in last]) - np.median([s[1] for s in first]))
        if frames <= 0:
            return 0.0
        return float(np.median([s[3] for s in last]) - np.median([s[3] for s in first])) / frames

    @property
    def ok(self) -> bool:
        return not self.problems

    def table(self) -> str:
        rows = [f"| {t:.0f} s | {n} | {g:,} | {b:,} | {r / 2**20:.1f} |"
                for t, n, g, b, r in self.samples]
        return "\n".join(["| time | frame | GPU bytes (chain + UI) | Python blocks | RSS MiB |",
                          "|---|---|---|---|---|", *rows])

    def summary(self) -> str:
        g = [s[2] for s in self.samples]
        third = max(1, len(self.samples) // 3)
        med = [float(np.median([s[-1] for s in part])) / 2**20
               for part in (self.samples[:third], self.samples[-third:])] if g else []
        r = [s[-1] / 2**20 for s in self.samples]
        head = (f"{self.seconds / 60:.1f} min, {self.frames:,} frames "
                f"({self.animated_frames:,} with an animation playing), {self.loads} loads, "
                f"{self.refused} refused files, {self.reloads} watch reloads of "
                f"{self.saves} saves ({self.unseen_saves} unseen); "
                f"{len(self.samples)} samples after the warm-up")
        if g:
            head += (f": GPU bytes {min(g):,} to {max(g):,}, Python heap "
                     f"{self.heap_per_frame:+.2f} blocks a frame, RSS {min(r):.1f} to "
                     f"{max(r):.1f} MiB (median of the first third {med[0]:.1f}, of the last "
                     f"{med[1]:.1f})")
        verdict = "flat" if self.ok else "NOT flat: " + "; ".join(self.problems[:5])
        return f"{head}. Verdict: {verdict}."


def trim_heap() -> None:
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _ui_chain_bytes(gpu) -> int:
    return sum(b for owner, b in gpu.tracker.by_owner().items() if not owner.startswith("scene"))


#: how long a save of the followed file may take to come back as a reload (the soak holds
#: the model shown until then, so the watch is not moved to the next model's files first)
SAVE_WAIT_S = 20.0


def soak(seconds: float, load_every: int = 60, touch_every: int = 150, touch_at: int = 0,
         sample_every: float = 10.0, seed: int = 14, say=print, min_samples: int = 0,
         max_seconds: float | None = None) -> Report:
    """Run for ``seconds``, and on until ``min_samples`` samples are taken (a state, not a
    time: on a busy machine the warm-up alone can outlast ``seconds``), at most ``max_seconds``
    in all. The warm-up is ``WARMUP_ROTATIONS`` full rotations of the models
    (every model, shader variant and texture size seen) and every stage shown once; samples
    follow, each on the watched model (reloaded
    for it) and the base parameters: like with like. A save of the followed file falls due on
    frames ``n % touch_every == touch_at`` and is written once the watched model is the one
    shown, no other load is under way (its end would move the watch) and its watch runs (``Follower.watching``: a write before that may go unseen); the
    next model load then waits for its reload (at most ``SAVE_WAIT_S``), so every save is
    judged: one not reloaded in time is counted in ``unseen_saves``."""
    rng = np.random.default_rng(seed)
    rep = Report()
    rotation = [MODELS / m for m in ROTATION if (MODELS / m).is_file()]
    with tempfile.TemporaryDirectory(prefix="pixelview-soak-") as tmp:
        watched = Path(tmp) / "watched" / Path(WATCHED).name
        shutil.copytree((MODELS / WATCHED).parent, watched.parent)
        original = watched.read_bytes()
        v = HeadlessViewer(BASE, watch=True, screenshot_dir=tempfile.gettempdir())
        core = v.core
        try:
            base = core.params
            core.open(str(watched))
            core.loader.wait()
            t0 = time.perf_counter()
            next_sample = None
            cycle = len(rotation) * 3 // 2 + 1     # loads in one rotation (every 3rd: watched)
            n = k = 0
            save_due, save = False, None      # save: (reloads before it, when it was written)
            cap = seconds if max_seconds is None else max(seconds, max_seconds)

            def running() -> bool:
                t = time.perf_counter() - t0
                return t < seconds or (len(rep.samples) < min_samples and t < cap)

            while running():
                n += 1
                stage, name, draw = CHANGES[n % len(CHANGES)]
                core.apply(params=core.params.set(stage, **{name: draw(rng)}))
                if n % 37 == 0:
                    names = v.pipeline.stage_names
                    core.apply(stage=names[(n // 37) % len(names)])
                if n % 150 == 75:
                    core.resize((280, 180), (280, 180))
                elif n % 150 == 80:
                    core.resize(BASE, BASE)
                if save is not None and (core.follow.reloads > save[0]
                                         or time.perf_counter() - save[1] > SAVE_WAIT_S):
                    rep.unseen_saves += core.follow.reloads == save[0]
                    save = None
                if n % load_every == 0 and save is None:
                    path = rotation[(k - k // 3) % len(rotation)] if k % 3 != 2 else watched
                    k += 1
                    _load(v, path, rep)
                save_due |= n % touch_every == touch_at
                if (save_due and save is None and core.model == str(watched)
                        and core.loader.busy is None
                        and core.follow.watching(str(watched))):
                    # an artist's save: the same model, written again (a comment line changes)
                    watched.write_bytes(original + f"# save {n}\n".encode())
                    save_due, save = False, (core.follow.reloads, time.perf_counter())
                    rep.saves += 1
                v.frame()
                if core.player.playing:
                    rep.animated_frames += 1
                if (next_sample is None and k >= WARMUP_ROTATIONS * cycle
                        and n >= 37 * len(v.pipeline.stage_names)):   # every stage shown
                    next_sample = time.perf_counter()          # the warm-up is over
                if (next_sample is not None and time.perf_counter() >= next_sample
                        and core.fb_size == BASE and save is None):
                    # not while a save waits for its reload: the sample's own load of the
                    # watched file would read the saved bytes and so hide the save's reload
                    _load(v, watched, rep)
                    _sample(v, base, rep, n, time.perf_counter() - t0)
                    say(f"soak {rep.samples[-1][0]:.0f} s: frame {n}, gpu "
                        f"{rep.samples[-1][2]:,} B, {rep.samples[-1][3]:,} Python blocks, "
                        f"rss {rep.samples[-1][4] / 2**20:.1f} MiB")
                    next_sample = time.perf_counter() + sample_every
            while save is not None:           # the last save: its reload, or its time up
                v.frame()
                if (core.follow.reloads > save[0]
                        or time.perf_counter() - save[1] > SAVE_WAIT_S):
                    rep.unseen_saves += core.follow.reloads == save[0]
                    save = None
            rep.seconds = time.perf_counter() - t0
            rep.frames = n
            rep.reloads = core.follow.reloads
        finally:
            v.release()
    _judge(rep)
    return rep


def _load(v, path: Path, rep: Report) -> None:
    core = v.core
    before = core.error
    core.open(str(path))
    core.loader.wait()
    v.frame()
    if core.model == str(path) and core.error is None:
        rep.loads += 1
        up = v.gpu.tracker.by_owner().get("scene", 0)
        rep.scene_bytes.setdefault(path.name, set()).add(up)
    elif core.error is not None and core.error != before:
        rep.refused += 1


def _sample(v, base, rep: Report, n: int, t: float) -> None:
    core = v.core
    current, stage = core.params, core.stage
    core.apply(params=base, stage="final")
    v.frame()
    gc.collect()
    trim_heap()
    rss = rss_bytes()                  # first: its first call imports psutil (6,000 blocks)
    rep.samples.append((t, n, _ui_chain_bytes(v.gpu), sys.getallocatedblocks(), rss))
    core.apply(params=current, stage=stage)


def _judge(rep: Report) -> None:
    if len(rep.samples) < 2:
        rep.problems.append(f"only {len(rep.samples)} samples (run longer)")
        return
    g0 = rep.samples[0][2]
    if any(s[2] != g0 for s in rep.samples):
        rep.problems.append(f"GPU bytes changed: {sorted({s[2] for s in rep.samples})}")
    # RSS: the median of the last third of the samples within 5 % of the first third's (a
    # trend, not the allocator's ups and downs), and no sample past 1.15 x that
    rss = [r for *_, r in rep.samples]
    third = max(1, len(rss) // 3)
    early, late = float(np.median(rss[:third])), float(np.median(rss[-third:]))
    if late > 1.05 * early:
        rep.problems.append(f"RSS grew: median {early / 2**20:.1f} MiB early, "
                            f"{late / 2**20:.1f} MiB late")
    if max(rss) > 1.15 * early:
        rep.problems.append(f"RSS peaked at {max(rss) / 2**20:.1f} MiB "
                            f"(early median {early / 2**20:.1f})")
    # Python heap: the blocks alive after a collection (objects, and what C extensions allocate
    # through Python's allocator: moderngl's native objects) grow by less than one a frame
    # between the thirds' medians; one object kept per frame is a leak (bounded caches settle)
    if rep.heap_per_frame >= 1.0:
        rep.problems.append(f"Python heap grew by {rep.heap_per_frame:.2f} blocks a frame")
    if rep.unseen_saves:
        rep.problems.append(f"{rep.unseen_saves} of {rep.saves} saves of the followed file "
                            f"not reloaded within {SAVE_WAIT_S:g} s")
    for name, ups in rep.scene_bytes.items():
        if len(ups) > 1:
            rep.problems.append(f"{name}'s upload cost {sorted(ups)} bytes at different loads")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pixelview.testing.soak",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=None)
    ap.add_argument("--seconds", type=float, default=None)
    ap.add_argument("--sample-every", type=float, default=None, help="seconds between samples")
    ap.add_argument("--load-every", type=int, default=60, help="frames between model loads")
    args = ap.parse_args(argv)
    seconds = args.seconds if args.seconds is not None else 60.0 * (args.minutes or 60.0)
    every = args.sample_every or max(2.0, min(60.0, seconds / 30))
    rep = soak(seconds, load_every=args.load_every, sample_every=every)
    print(rep.summary())
    print(rep.table())
    return 0 if rep.ok else 1


if __name__ == "__main__":
    sys.exit(main())
