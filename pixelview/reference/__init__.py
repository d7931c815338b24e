"""The independent float64 numpy reference of every stage of the chain (``docs/algorithm.md``).

Written from the equations of the spec, not from the shaders: the GPU parity tests compare each
GPU stage against these functions with the tolerances of ``tests/tolerances.py``.

Modules, in chain order: ``color`` (sRGB curve, luma weights), ``lighting`` (stage 0 position
reconstruction, stage 1 eq. 1-3), ``edges`` (stages 2-7b: greyscale, eq. 6/7 Gaussian, eq. 4/5
Sobel, OpenCV's NMS, hysteresis, eq. 8 sub-pixel, geometry edges), ``pixelate`` (stage 8),
``dither`` (stage 9, eq. 9-11), ``chain`` (stages 2-10 together), ``synthetic`` (test images with
exactly known edges), ``subpixel_study`` (the accuracy study of ``docs/subpixel.md``).
"""
