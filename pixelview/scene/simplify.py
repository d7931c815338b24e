"""meshoptimizer's edge-collapse simplifier with its attribute metric (issue 13's levels of
detail): ``meshopt_simplifyWithAttributes`` called through ctypes with its C signature declared
here. The installed Python package (meshoptimizer 0.2.30a0) wraps that entry point without
declaring its argument types, so ctypes would pass the float error bound as a double and the
``size_t`` counts as C ints (its wrapper raises on numpy scalars); ``meshopt_simplify``, which
it does declare, is the position-only fallback used when a mesh has no normals.
"""

from __future__ import annotations

import ctypes
from functools import lru_cache

import meshoptimizer as mo
import numpy as np
from meshoptimizer._loader import lib

_U = ctypes.POINTER(ctypes.c_uint)
_F = ctypes.POINTER(ctypes.c_float)


@lru_cache(maxsize=1)
def _with_attributes():
    fn = ctypes.CDLL(lib._name).meshopt_simplifyWithAttributes   # our own handle, our own types
    fn.argtypes = [_U, _U, ctypes.c_size_t,                       # destination, indices, count
                   _F, ctypes.c_size_t, ctypes.c_size_t,          # positions, count, stride
                   _F, ctypes.c_size_t, _F, ctypes.c_size_t,      # attributes, stride, weights, n
                   ctypes.POINTER(ctypes.c_ubyte),                # vertex_lock (NULL)
                   ctypes.c_size_t, ctypes.c_float, ctypes.c_uint,  # target count, error, options
                   _F]                                            # result_error
    fn.restype = ctypes.c_size_t
    return fn


def simplify(indices: np.ndarray, positions: np.ndarray, bound: float,
             attributes: np.ndarray | None = None, weight: float = 0.0) -> tuple[np.ndarray, float]:
    """Simplify the triangle list ``indices`` (flat uint32) over ``positions`` (n x 3 float32)
    as far as the absolute error ``bound`` (local units) allows: the new flat index list (over
    the same vertices) and the error it realised. With ``attributes`` (n x k float32) and
    ``weight`` > 0, an attribute deviation of 1 costs ``weight`` x the mesh's extent in the
    error (meshoptimizer scales positions to the unit cube for its metric)."""
    src = np.ascontiguousarray(indices, np.uint32).ravel()
    pos = np.ascontiguousarray(positions, np.float32)
    dest = np.zeros(src.size, np.uint32)
    if attributes is None or weight <= 0.0:
        err = np.zeros(1, np.float32)
        n = mo.simplify(dest, src, pos, target_index_count=3, target_error=float(bound),
                        options=mo.SIMPLIFY_ERROR_ABSOLUTE, result_error=err)
        return dest[:n].copy(), float(err[0])
    attr = np.ascontiguousarray(attributes, np.float32)
    k = attr.shape[1]
    weights = np.full(k, weight, np.float32)
    err = ctypes.c_float(0.0)
    n = _with_attributes()(dest.ctypes.data_as(_U), src.ctypes.data_as(_U), src.size,
                           pos.ctypes.data_as(_F), pos.shape[0], pos.strides[0],
                           attr.ctypes.data_as(_F), attr.strides[0],
                           weights.ctypes.data_as(_F), k, None,
                           3, float(bound), mo.SIMPLIFY_ERROR_ABSOLUTE, ctypes.byref(err))
    return dest[:n].copy(), float(err.value)
