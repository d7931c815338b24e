"""pixelview: live pixel art from 3-D models on the GPU.

Implements Hou et al. 2023, "Real-Time Pixelated Non-Photorealistic Rendering Method"
(lighting -> Canny edges with sub-pixel refinement -> pixelation -> ordered dither).
"""

__version__ = "0.1.0"

from .errors import GPUError, LoadError, ParamError, PixelviewError  # noqa: E402,F401
from .params import (  # noqa: E402,F401
    CameraParams, ChainParams, DitherParams, EdgeParams, LightingParams, OutputParams,
    PixelateParams,
)
