# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Elementwise functions of float64 arrays through the C library's libm.

The same bits whatever numpy's SIMD dispatch picks.

numpy evaluates `np.sin`, `np.cos`, `np.exp`, `np.tanh` of arrays with its own vector code
where the CPU has the instructions for it (AVX2, AVX-512) and with libm where it has not,
and the two differ in the last bit of some results: a weight fit or a regressor computed
with them would differ from one CPU to another. These maps call libm element by element
(numba's `math.*` lowers to libm, as every compiled kernel of the project does), so their
results are those of the scalar code in the control loop itself.
"""

from __future__ import annotations

import math

import numpy as np

from rip_core.jit import njit


SIN, COS, TANH, LOGISTIC = range(4)


@njit
def _map_kernel(function, x, out):
    for i in range(x.shape[0]):
        v = x[i]
        if function == SIN:
            out[i] = math.sin(v)
        elif function == COS:
            out[i] = math.cos(v)
        elif function == TANH:
            out[i] = math.tanh(v)
        else:
            out[i] = 1.0 / (1.0 + math.exp(-v))


def _apply(function: int, x) -> np.ndarray:
    """Map `x`'s elements, keeping `x`'s shape (a 0-d array for a number)."""
    x = np.asarray(x, dtype=np.float64)
    flat = np.ascontiguousarray(x.reshape(-1))
    out = np.empty_like(flat)
    _map_kernel(function, flat, out)
    return out.reshape(x.shape)


def sin(x) -> np.ndarray:
    """Return the sine of each element [rad]."""
    return _apply(SIN, x)


def cos(x) -> np.ndarray:
    """Return the cosine of each element [rad]."""
    return _apply(COS, x)


def tanh(x) -> np.ndarray:
    """Return the hyperbolic tangent of each element."""
    return _apply(TANH, x)


def logistic(x) -> np.ndarray:
    """Return 1 / (1 + exp(-x)) of each element."""
    return _apply(LOGISTIC, x)
