# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Throughput of `rip scenario sweep`: simulated closed-loop seconds per wall second.

Runs the sweep of the robustness floors (swing-up, then tracking 0.5 sin(0.5 t); 100, 250
and 1000 Hz; delay 0 and 1 sample; 4000-count encoders; P spread 0.2 and 0.3; 30 s a run)
on the process pool, and prints:
  - runs, simulated seconds, wall time and sim s per wall s of the whole sweep (floor: 2000
    on a 2-core machine), with the machine's load average before and after,
  - the CPU time the workers used and how many cores that kept busy on average (a figure
    well below the worker count means other work took the cores),
  - per condition, the loop's own rate (sim s per s of compiled loop),
and a final JSON line with the figures.

    python benchmarks/sweep_throughput.py [--draws 100] [--duration 30] [--workers N]
"""

import argparse
import json
import os
import resource

from rip_bringup.cli import build_parser
from rip_bringup.sweep import Progress, default_workers, execute, plan_sweep
from rip_core.jit import COMPILED

FLOOR = 2000.0


def children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--draws', default='100')
    ap.add_argument('--duration', default='30')
    ap.add_argument('--workers', type=int, default=default_workers())
    args = ap.parse_args()
    argv = ['scenario', 'sweep', 'swing-up', '--draws', args.draws, '--duration', args.duration,
            '--score-from', str(max(0.0, float(args.duration) - 20.0)),
            '--rates', '100', '250', '1000', '--delays', '0', '1', '--spread', '0.2', '0.3',
            '--set', 'frequency=0.5']
    plan = plan_sweep(build_parser().parse_args(argv))
    load_before = os.getloadavg()
    cpu_before = children_cpu_s()
    result, _ = execute(plan, args.workers, None, Progress(len(plan.tasks)))
    cpu = children_cpu_s() - cpu_before
    load_after = os.getloadavg()
    wall = result['wall_time_s']
    print(f'rip {" ".join(argv[1:])}  (numba compiled: {COMPILED}, {args.workers} workers)')
    print(f'  {result["runs"]} runs, {result["sim_time_s"]:.0f} simulated s in {wall:.1f} s '
          f'wall: {result["sim_s_per_wall_s"]:.0f} sim s per wall s (floor {FLOOR:g})')
    print(f'  workers used {cpu:.1f} s of CPU: {cpu / wall:.2f} cores busy on average, '
          f'{result["sim_time_s"] / cpu:.0f} sim s per CPU s')
    print(f'  load average before {load_before[0]:.2f}, after {load_after[0]:.2f} '
          f'({os.cpu_count()} cores)')
    for c in result['conditions']:
        print(f'    spread {c["spread"]:.1f} {c["rate_hz"]:6g} Hz delay {c["delay_samples"]}: '
              f'balanced {c["balanced_fraction"]:.2f}, loop '
              f'{c["sim_time_s"] / c["wall_time_s"]:.0f} sim s per s')
    print(json.dumps({
        'runs': result['runs'], 'sim_time_s': result['sim_time_s'], 'wall_time_s': wall,
        'sim_s_per_wall_s': result['sim_s_per_wall_s'], 'floor_sim_s_per_wall_s': FLOOR,
        'workers': args.workers, 'worker_cpu_s': cpu, 'cores_busy': cpu / wall,
        'loadavg_before': load_before[0], 'loadavg_after': load_after[0]}))


if __name__ == '__main__':
    main()
