"""
Compile the numeric kernels into numba's disk cache before anything needs them.

A node compiles what it has not found in the cache when it starts: on a fresh install that
is about 20 s of a controller that is not yet listening. `python -m
rip_controller.precompile` (scripts/bootstrap runs it) fills the cache once per version of
the kernels' source (rip_core.jit names the cache after it) and returns at once after that.
"""

import sys
from pathlib import Path

from rip_core.jit import COMPILED, cache_dir

MARKER = 'precompiled'


def main() -> int:
    marker = Path(cache_dir()) / MARKER
    if not COMPILED or marker.exists():
        return 0
    print('[precompile] compiling the controller and simulation kernels into '
          f'{marker.parent} (once per version of their source, about 20 s)', file=sys.stderr)
    from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
    from rip_controller.gains import ControllerParams
    from rip_controller.supervisor import warm_up
    warm_up(ControllerParams())
    run_closed_loop(ClosedLoopSetup(duration=0.01))
    marker.touch()
    return 0


if __name__ == '__main__':
    sys.exit(main())
