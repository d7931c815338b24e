"""pixelview: live pixel art from 3-D models on the GPU.

Implements Hou et al. 2023, "Real-Time Pixelated Non-Photorealistic Rendering Method"
(lighting -> Canny edges with sub-pixel refinement -> pixelation -> ordered dither).

As a library (docs/library.md): ``pixelview.render(model, **params)`` -> an RGBA array,
``pixelview.sprite_sheet(model, out, **params)`` -> a ``Sheet``, ``with pixelview.Renderer()
as r`` for one GL context over many calls, ``pixelview.parameters(**params)`` ->
``ChainParams``. (``pixelview.sprites`` is the package of the ``sprites`` command.)
"""

__version__ = "0.1.0"

from .errors import (  # noqa: E402,F401
    GPUError, LoadError, ParamError, PixelviewError, PixelviewWarning,
)
from .params import (  # noqa: E402,F401
    CameraParams, ChainParams, DitherParams, EdgeParams, LightingParams, OutputParams,
    PixelateParams,
)

#: the library API, imported on first use: ``pixelview.api`` brings numpy, moderngl and the
#: chain, which ``import pixelview`` (and the CLI's start) should not pay for
_API = ("Renderer", "parameters", "render", "sprite_sheet", "write_sheet")


def __getattr__(name: str):
    if name in _API:
        from . import api          # heavy: numpy, moderngl, the pipeline (see above)
        return getattr(api, name)
    if name == "Sheet":
        from .sprites.sheet import Sheet   # heavy: numpy
        return Sheet
    raise AttributeError(f"module 'pixelview' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_API) + ["Sheet"])
