# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Real-time factor of open-loop plant stepping (RK4 at 1 kHz, 60 s simulated).

Prints the best of five runs and the median, measured now on this machine, then the same
figures as one JSON line.
"""

import json
import math
import statistics
import time

from rip_model.integrate import simulate_open_loop
from rip_model.params import PlantParams


def main() -> None:
    params = PlantParams()
    torques = [0.2 * math.sin(0.002 * k) for k in range(60000)]
    walls = []
    for _ in range(5):
        start = time.perf_counter()
        simulate_open_loop(params, (0.0, math.pi - 0.1, 0.0, 0.0), torques, 0.001, 0.001)
        walls.append(time.perf_counter() - start)
    print('plant RK4 at 1 kHz, 60 s simulated, 5 runs')
    print(f'  wall time   best {min(walls):.3f} s   median {statistics.median(walls):.3f} s')
    print(f'  real-time factor   best {60 / min(walls):.0f}x   median {60 / statistics.median(walls):.0f}x'
          '   (floor 200x)')
    print(json.dumps({'benchmark': 'plant_realtime', 'simulated_s': 60, 'runs': 5,
                      'wall_best_s': min(walls), 'wall_median_s': statistics.median(walls),
                      'realtime_best': 60 / min(walls),
                      'realtime_median': 60 / statistics.median(walls)}))


if __name__ == '__main__':
    main()
