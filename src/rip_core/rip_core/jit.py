# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Optional compilation of numeric hot paths.

`njit` is numba's `njit(cache=True)` when numba is installed; otherwise it returns the function
unchanged, so the same source runs interpreted (correct, and the same bits, but slower: the
loop by two orders of magnitude, the identification's fits by minutes, so numba is in
requirements.txt). Functions decorated
with it take and return plain floats, numpy arrays and tuples of them. Where the disk cache
lives: rip_core.kernel_cache.
"""

import os

from rip_core import kernel_cache

os.environ.setdefault('NUMBA_CACHE_DIR', kernel_cache.cache_dir())


try:
    from numba import config as _numba_config, njit as _numba_njit
except ImportError:  # pragma: no cover - exercised only where numba is missing
    _numba_njit = None
else:   # numba read the environment when it was imported: perhaps before this module
    _numba_config.CACHE_DIR = os.environ['NUMBA_CACHE_DIR']

COMPILED = _numba_njit is not None


def njit(function=None, *, inline: bool = False):
    """
    Compile `function` with numba (cached on disk) when available.

    `inline` asks numba to inline it into its compiled callers (the small helpers of a hot loop
    that take large argument tuples, which a call would copy).
    """
    def compile_(f):
        if not COMPILED:
            return f
        return _numba_njit(cache=True, inline='always' if inline else 'never')(f)
    return compile_ if function is None else compile_(function)
