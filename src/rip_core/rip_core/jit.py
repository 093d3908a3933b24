"""
Optional compilation of numeric hot paths.

`njit` is numba's `njit(cache=True)` when numba is installed; otherwise it returns the function
unchanged, so the same source runs interpreted (correct, only slower). Functions decorated
with it take and return plain floats, numpy arrays and tuples of them.

The disk cache: numba checks a cached function against its own source file only, not
against the kernels it calls from other files, so an edited kernel could go on running in
a stale caller. The cache therefore lives in a directory named by a digest of every source
file of the packages that hold kernels (KERNEL_PACKAGES): any change starts a fresh cache.
NUMBA_CACHE_DIR, when set, is used as it is.
"""

import hashlib
import importlib.util
import os
from pathlib import Path

KERNEL_PACKAGES = ('rip_core', 'rip_sim', 'rip_controller')


def _source_digest() -> str:
    digest = hashlib.sha1()
    for package in KERNEL_PACKAGES:
        spec = importlib.util.find_spec(package)
        for root in (spec.submodule_search_locations or []) if spec else []:
            for path in sorted(Path(root).glob('*.py')):
                digest.update(path.name.encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _cache_dir() -> str:
    base = Path(os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache')
    return str(base / 'rip' / 'numba' / _source_digest())


os.environ.setdefault('NUMBA_CACHE_DIR', _cache_dir())


def cache_dir() -> str:
    """Where the compiled kernels are cached."""
    return os.environ['NUMBA_CACHE_DIR']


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
