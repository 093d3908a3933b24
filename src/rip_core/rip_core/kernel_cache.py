# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Where numba's disk cache of the kernels lives, and whether it has been filled.

Without importing numba, so that a launcher can ask cheaply before it starts real-time nodes.

The cache lives in a directory named by a digest of every source file of the packages that
hold kernels (KERNEL_PACKAGES) and of where they are: numba checks a cached function against
its own source file only, not against the kernels it calls from other files, so any change
starts a fresh cache; and numba keys its entries by the source file's path, so a second
copy of the same source (a colcon install beside the source tree) has a cache of its own,
which the precompile step fills for it. NUMBA_CACHE_DIR, when set, is used as it is.
`python -m rip_controller.precompile` fills it and leaves FILLED_MARKER in it.
"""

import hashlib
import importlib.util
import os
from pathlib import Path

KERNEL_PACKAGES = ('rip_core', 'rip_model', 'rip_sim', 'rip_controller')
FILLED_MARKER = 'precompiled'


def source_digest() -> str:
    """Return a digest of every source file of KERNEL_PACKAGES and its place (16 hex digits)."""
    digest = hashlib.sha1()
    for package in KERNEL_PACKAGES:
        spec = importlib.util.find_spec(package)
        for root in (spec.submodule_search_locations or []) if spec else []:
            digest.update(str(Path(root).resolve()).encode())
            for path in sorted(Path(root).glob('*.py')):
                digest.update(path.name.encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> str:
    """NUMBA_CACHE_DIR if set, else ~/.cache/rip/numba/<digest of the kernels' source>."""
    if os.environ.get('NUMBA_CACHE_DIR'):
        return os.environ['NUMBA_CACHE_DIR']
    base = Path(os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache')
    return str(base / 'rip' / 'numba' / source_digest())


def filled() -> bool:
    """Whether the precompile step has filled the cache of this version of the kernels."""
    return (Path(cache_dir()) / FILLED_MARKER).exists()


def needs_filling() -> bool:
    """Whether numba is installed (the kernels compile) and the cache is not filled."""
    return importlib.util.find_spec('numba') is not None and not filled()
