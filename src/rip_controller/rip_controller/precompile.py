# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Compile the numeric kernels into numba's disk cache before anything needs them.

A node compiles what it has not found in the cache when it starts: on a fresh install that
is many seconds of a controller that is not yet listening (and in real time, under SCHED_FIFO
on the loop's CPU, of a set that records nothing). `python -m rip_controller.precompile`
(scripts/bootstrap runs it, and `rip launch` when an edit of the kernels' source has left
the cache empty) fills the cache once per version of that source (rip_core.kernel_cache
names the cache after it) and returns at once after that.
"""

import sys
from pathlib import Path

import numpy as np

from rip_core import libm, linalg
from rip_core.jit import COMPILED
from rip_core.kernel_cache import FILLED_MARKER, cache_dir


def main() -> int:
    marker = Path(cache_dir()) / FILLED_MARKER
    if not COMPILED or marker.exists():
        return 0
    print('[precompile] compiling the controller and simulation kernels into '
          f'{marker.parent} (once per version of their source)', file=sys.stderr)
    from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
    from rip_controller.gains import ControllerParams
    from rip_controller.supervisor import warm_up
    from rip_model.integrate import simulate_open_loop
    from rip_model.params import PlantParams
    warm_up(ControllerParams())
    run_closed_loop(ClosedLoopSetup(duration=0.01))
    square = np.eye(2)     # the identification's fixed-order algebra (rip_core.linalg)
    linalg.eigh(square), linalg.lstsq(square, np.ones(2)), linalg.inv(square)
    linalg.convolve(np.ones(3), np.ones(2), 'same'), libm.sin(np.ones(2))
    simulate_open_loop(PlantParams(), (0.0, 0.0, 0.0, 0.0), [0.0], 0.001, 0.001, check=True)
    marker.touch()
    return 0


if __name__ == '__main__':
    sys.exit(main())
