# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Real-time factor of the headless closed loop (paper-case1, 20 s simulated, 1 kHz control).

Prints, measured now on this machine:
  - the cold run (first run in this process: includes fitting the initial weights and
    loading the compiled kernels from numba's cache),
  - the best, median and worst of WARM_RUNS warm runs (each about 30 ms: one stall of the
    host shows in one run, and the median of many is the loop's own figure),
  - the cost per simulated second for 10, 20 and 50 hidden neurons per network,
then the same figures as one JSON line.
"""

import json
import statistics
import time
from dataclasses import replace

from rip_controller.closed_loop import run_closed_loop
from rip_core.jit import COMPILED
from rip_studies.scenarios import SCENARIOS

WARM_RUNS = 15


def timed(setup) -> float:
    start = time.perf_counter()
    run_closed_loop(setup)
    return time.perf_counter() - start


def main() -> None:
    setup = SCENARIOS['paper-case1'].setup
    sim = setup.duration
    cold = timed(setup)
    warm = [timed(setup) for _ in range(WARM_RUNS)]
    print(f'paper-case1, {sim:g} s simulated, control 1 kHz, plant RK4 1 kHz '
          f'(numba compiled: {COMPILED})')
    print(f'  cold run   {cold:.3f} s wall   {sim / cold:6.0f}x real time')
    print(f'  warm runs  best {min(warm):.3f} s ({sim / min(warm):.0f}x)   '
          f'median {statistics.median(warm):.3f} s ({sim / statistics.median(warm):.0f}x)   '
          f'worst {max(warm):.3f} s ({sim / max(warm):.0f}x) of {len(warm)}'
          '   (floor 500x)')
    print('  cost per simulated second by hidden neurons (median of 3 warm runs):')
    per_neurons = {}
    for neurons in (10, 20, 50):
        s = replace(setup, controller=replace(setup.controller, hidden_neurons=neurons))
        timed(s)
        wall = statistics.median(timed(s) for _ in range(3))
        per_neurons[neurons] = 1e3 * wall / sim
        print(f'    {neurons:3d} neurons   {1e3 * wall / sim:6.2f} ms per simulated s   '
              f'{sim / wall:5.0f}x real time')
    print(json.dumps({'benchmark': 'scenario_realtime', 'scenario': 'paper-case1',
                      'simulated_s': sim, 'compiled': COMPILED, 'cold_s': cold,
                      'cold_realtime': sim / cold, 'warm_best_s': min(warm),
                      'warm_best_realtime': sim / min(warm),
                      'warm_median_s': statistics.median(warm),
                      'warm_median_realtime': sim / statistics.median(warm),
                      'warm_worst_realtime': sim / max(warm), 'warm_runs': len(warm),
                      'ms_per_simulated_s_by_neurons': per_neurons}))


if __name__ == '__main__':
    main()
