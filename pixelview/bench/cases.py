"""What the benchmark measures: the case lists (full and ``--quick``), the knobs that trade
accuracy for speed, the paper's Tables 1 and 2, and the goals of issue 4."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..params import ChainParams

#: Hou et al. 2023, Table 2 (same scene): lights -> (CPU ms, GPU ms); RTX 2060 / Ryzen 7 4800H
PAPER_TABLE2 = {1: (16.47, 14.88), 5: (34.24, 22.15), 10: (56.45, 30.21), 25: (78.24, 36.97),
                50: (99.52, 43.23), 75: (123.78, 65.12), 100: (154.123, 80.21)}

#: Table 1 (same lighting): triangle bin -> (scenes, CPU ms, GPU ms)
PAPER_TABLE1 = {(0, 10): (15, 15.32, 35.3), (10, 100): (15, 35.64, 42.4),
                (100, 1000): (10, 21.3, 23.31), (1000, 10000): (10, 45.29, 67.45),
                (10000, 50000): (15, 33.68, 95.36), (50000, 100000): (15, 45.21, 59.84),
                (100000, 150000): (20, 30.5, 88.65)}

#: a generated sphere per Table 1 bin
BIN_TRIANGLES = (8, 80, 500, 1010, 5000, 30000, 75000, 149500)   # ~1k and ~150k: the goals


def bin_of(triangles: int):
    for (lo, hi) in PAPER_TABLE1:
        if lo <= triangles < hi or (hi == 150000 and triangles == hi):
            return (lo, hi)
    return None


def base_params(size=(1280, 720), P: int = 4, lights: int = 1) -> ChainParams:
    """The chain's defaults with the benchmark's size, PixelSize and light count."""
    return (ChainParams().set("output", size=tuple(size)).set("pixelate", pixel_size=P)
            .set("lighting", lights=lights))


def paper_path(p: ChainParams) -> ChainParams:
    return p


def fast_path(p: ChainParams) -> ChainParams:
    """Lighting, Canny and block colours on the block grid (``lighting.resolution = block``)."""
    return p.set("lighting", resolution="block")


PATHS = {"paper": paper_path, "fast": fast_path}


@dataclass(frozen=True)
class Knob:
    """A setting that trades accuracy for speed: its name, the parameter changes, and what it
    is (for the report)."""

    name: str
    changes: dict
    what: str

    def apply(self, p: ChainParams) -> ChainParams:
        return p.apply(self.changes)


KNOBS = (
    Knob("exact (paper path)", {}, "every stage at full resolution, exact hysteresis, fp32"),
    Knob("hysteresis cap 8", {"edge": {"hysteresis_passes": 8}}, "at most 8 growth passes"),
    Knob("hysteresis cap 16", {"edge": {"hysteresis_passes": 16}}, "at most 16 growth passes"),
    Knob("hysteresis cap 32", {"edge": {"hysteresis_passes": 32}}, "at most 32 growth passes"),
    Knob("hysteresis cap 64", {"edge": {"hysteresis_passes": 64}}, "at most 64 growth passes"),
    Knob("Gaussian 5x5", {"edge": {"blur_size": 5}}, "blur_size 5 (reference: the same size)"),
    Knob("Gaussian 7x7", {"edge": {"blur_size": 7}}, "blur_size 7 (reference: the same size)"),
    Knob("fp16 intermediates", {"edge": {"precision": "fp16"}}, "blur, gradients, NMS in fp16"),
    Knob("no sub-pixel", {"edge": {"subpixel": False}}, "eq. 8 off: outline blocks of the pixels"),
    Knob("edges at block res", {"edge": {"resolution": "block"}},
         "Canny on the pixelated image (lighting at full resolution)"),
    Knob("fast path (lighting at block res)", {"lighting": {"resolution": "block"}},
         "G-buffer, lighting and Canny on the block grid"),
    Knob("fast path + fp16", {"lighting": {"resolution": "block"}, "edge": {"precision": "fp16"}},
         "the fast path with fp16 edge intermediates"),
)

QUICK_KNOBS = ("exact (paper path)", "hysteresis cap 8", "fp16 intermediates",
               "edges at block res", "fast path (lighting at block res)")


@dataclass
class Cases:
    """One benchmark run's case lists and frame counts."""

    quick: bool
    warmup: int = 3
    frames: int = 15
    pass_frames: int = 7
    batches: int = 2                 # sweeps over a section's rows; each row keeps its best
    resolutions: tuple = ((640, 360), (1280, 720), (1920, 1080), (3840, 2160))
    pixel_sizes: tuple = (1, 4, 8)
    lights: tuple = tuple(PAPER_TABLE2)
    triangles: tuple = BIN_TRIANGLES
    models: bool = True
    knobs: tuple = tuple(k.name for k in KNOBS)
    main_size: tuple = (1280, 720)
    main_P: int = 4
    accuracy_size: tuple = (1280, 720)
    opencv_frames: int = 5           # distinct camera angles (same frames for every chain)
    opencv_repeats: int = 5
    reference_repeats: int = 2
    gl33: bool = True
    close_up: float = 0.45           # camera.distance of the close-up (most of the frame covered)
    extra: dict = field(default_factory=dict)

    @classmethod
    def make(cls, quick: bool) -> "Cases":
        if not quick:
            return cls(quick=False)
        return cls(quick=True, warmup=1, frames=3, pass_frames=2, batches=1,
                   resolutions=((320, 180), (640, 360)), pixel_sizes=(1, 4),
                   lights=(1, 10), triangles=(80, 5000), models=False,
                   knobs=QUICK_KNOBS, main_size=(640, 360), accuracy_size=(320, 180),
                   opencv_frames=2, opencv_repeats=2, reference_repeats=1, gl33=True)


#: issue 4's goals (1280x720, PixelSize 4, the default scene, this machine)
GOALS = {
    "frame_ms": 8.0,            # full chain, 1 light, median
    "lights_ratio": 2.0,        # 100 lights / 1 light
    "triangles_ratio": 1.5,     # 150k triangles / 1k
    "opencv_speedup": 3.0,      # GPU chain vs OpenCV CPU chain, same frame
    "hysteresis_share": 0.25,   # exact hysteresis / chain time
}


def goal(goal: str, value: float, target: float, unit: str, at_most: bool = True) -> dict:
    """One goal: ``off_by`` > 1 means missed by that factor (value / target for an upper bound,
    target / value for a lower bound)."""
    met = value <= target if at_most else value >= target
    off = value / target if at_most else (target / value if value else float("inf"))
    return {"goal": goal, "value": round(float(value), 4), "target": target, "unit": unit,
            "at_most": at_most, "met": bool(met), "off_by": round(float(off), 3)}
