"""
Optional compilation of numeric hot paths.

`njit` is numba's `njit(cache=True)` when numba is installed; otherwise it returns the function
unchanged, so the same source runs interpreted (correct, only slower). Functions decorated
with it take and return plain floats and numpy arrays.
"""

try:
    from numba import njit as _numba_njit
except ImportError:  # pragma: no cover - exercised only where numba is missing
    _numba_njit = None

COMPILED = _numba_njit is not None


def njit(function):
    """Compile `function` with numba (cached on disk) when available."""
    return _numba_njit(cache=True)(function) if COMPILED else function
