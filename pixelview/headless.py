"""The headless chain as library calls: render a model file or stylize an image file to an RGBA
array, write the stages, all on an EGL context. The CLI (pixelview/cli.py) is a thin layer over
these functions."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .color import srgb_encode, to_codes
from .errors import LoadError
from .gpu.context import GPU
from .image_files import pil
from .params import ChainParams
from .chain.pipeline import Frame, Pipeline
from .chain.request import RenderRequest
from .scene.readers.load import load_scene
from .chain.visibility import empty_frame_warning

MAX_IMAGE_PIXELS = 16384 * 16384


@dataclass
class Result:
    """A rendered frame. Its stage textures live as long as its pipeline: ``release()`` (or
    ``with``) frees the pipeline and, if the call made one, the GPU context."""

    image: np.ndarray                 # H x W x 4 uint8, row 0 = top
    frame: Frame
    pipeline: Pipeline
    warnings: list = field(default_factory=list)
    own_gpu: bool = False
    files: list = field(default_factory=list)   # what a model read (Scene.files)
    errors: list = field(default_factory=list)  # Scene.errors: the model loaded regardless

    def release(self) -> None:
        self.pipeline.release()
        if self.own_gpu:
            self.pipeline.gpu.release()

    def __enter__(self) -> "Result":
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def load_image(path) -> np.ndarray:
    """An image file as H x W x 4 uint8 (sRGB), or LoadError with a one-line cause."""
    Image = pil()[0]

    path = Path(path)
    if not path.is_file():
        raise LoadError(path, "file not found")
    try:
        with Image.open(path) as img:
            w, h = img.size
            if w * h > MAX_IMAGE_PIXELS or w < 1 or h < 1:
                raise LoadError(path, f"image of {w}x{h} pixels is beyond the "
                                      f"{MAX_IMAGE_PIXELS} pixel limit")
            img.load()
            return np.asarray(img.convert("RGBA"))
    except LoadError:
        raise
    except Image.DecompressionBombError as e:
        raise LoadError(path, f"image too large ({e})") from None
    except (OSError, ValueError, SyntaxError) as e:
        raise LoadError(path, f"not a readable image ({type(e).__name__}: {e})") from None


# the block image read back and upscaled on the CPU: cheaper here than the upscale pass and a
# W x H read-back (docs/performance.md, "The path to the screen"); the same bytes
PRESENT = "blocks"


def final_image(frame: Frame) -> np.ndarray:
    return frame.final_rgba8()


def dump_request(timing: bool = False, dump: bool = False) -> RenderRequest:
    """The request of a CLI render: every optional stage kept for ``--dump-stages``, the final
    image presented from its block image (``PRESENT``)."""
    if dump:
        return RenderRequest.everything(timing=timing, present=PRESENT)
    return RenderRequest(timing=timing, present=PRESENT)


HEADLESS = RenderRequest(present=PRESENT)


def render_file(model, params: ChainParams, gpu: GPU | None = None,
                request: RenderRequest = HEADLESS, limits=None) -> Result:
    """Load ``model`` (within ``limits``, a scene.limits.LoadLimits; None: the defaults) and
    render it through the chain (``gpu``: a context to use, else a new headless one that the
    Result owns)."""
    scene = load_scene(model, limits)
    own = gpu is None
    gpu = gpu or GPU.headless()
    pipe = Pipeline(gpu)
    pipe.set_scene(scene)
    frame = pipe.render(params, request)
    warnings = list(scene.warnings)
    empty = empty_frame_warning(frame, scene)
    if empty:
        warnings.append(empty)
    return Result(image=final_image(frame), frame=frame, pipeline=pipe,
                  warnings=warnings, own_gpu=own, files=list(scene.files),
                  errors=list(scene.errors))


def stylize_file(image_path, params: ChainParams, gpu: GPU | None = None,
                 request: RenderRequest = HEADLESS) -> Result:
    """The post chain on an image file."""
    img = load_image(image_path)
    own = gpu is None
    gpu = gpu or GPU.headless()
    pipe = Pipeline(gpu)
    frame = pipe.stylize(img, params, request)
    return Result(image=final_image(frame), frame=frame, pipeline=pipe, own_gpu=own)


def _visual(name: str, a: np.ndarray) -> np.ndarray:
    """A float stage as an 8-bit picture for --dump-stages (the .npy keeps the real values)."""
    a = np.nan_to_num(np.asarray(a, np.float64))
    if name in ("gray", "blur"):
        v = a / 255.0
    elif name in ("gx", "gy"):
        m = max(float(np.abs(a).max()), 1e-12)
        v = 0.5 + 0.5 * a / m
    elif name in ("magnitude", "nms"):
        v = a / max(float(a.max()), 1e-12)
    elif name == "depth":
        cov = a > 0
        v = np.zeros_like(a)
        if cov.any():
            lo, hi = float(a[cov].min()), float(a[cov].max())
            v[cov] = 1.0 - 0.85 * (a[cov] - lo) / max(hi - lo, 1e-30)
    elif name == "normal":
        v = 0.5 + 0.5 * a
    elif name == "subpixel":
        v = np.concatenate([0.5 + a / 3.0, np.zeros(a.shape[:2] + (1,))], axis=2)
    elif name == "lit":
        v = srgb_encode(a)
    else:
        v = a
    return to_codes(v)


DUMP_STAGES = ("lit", "depth", "normal", "color", "gray", "blur", "gx", "gy", "magnitude", "nms",
               "edges", "subpixel", "pixelated", "dithered", "outline", "final")


def dump_stages(frame: Frame, directory) -> list[Path]:
    """Every stage the frame ran as float32 ``.npy`` and a ``.png`` picture of it."""
    Image = pil()[0]

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name in DUMP_STAGES:
        if name not in frame.stages:
            continue
        a = frame.read(name).astype(np.float32)
        np.save(directory / f"{name}.npy", a)
        Image.fromarray(_visual(name, a)).save(directory / f"{name}.png")
        written += [directory / f"{name}.npy", directory / f"{name}.png"]
    return written
