"""Throughput of `rip scenario sweep`: simulated closed-loop seconds per wall second.

Runs the sweep the issue's floors name (swing-up, 100/250/1000 Hz, delay 0 and 1 sample,
4000-count encoders, P spread 0.2) with a few draws on the process pool, and prints:
  - runs, simulated seconds, wall time and sim s per wall s of the whole sweep (floor: 2000
    on a 2-core machine), with the machine's load average before and after,
  - a cProfile of one run (swing-up, nominal plant, 1 kHz) in this process: the top entries
    by own time, and the shares of the loop's parts,
and a final JSON line with the figures.

    python benchmarks/sweep_throughput.py [--draws 4] [--duration 25] [--workers N]
"""

import argparse
import cProfile
import io
import json
import os
import pstats
import time
from dataclasses import replace

from rip_bringup.cli import build_parser
from rip_bringup.scenarios import SCENARIOS
from rip_bringup.sweep import Progress, default_workers, execute, plan_sweep
from rip_controller.closed_loop import run_closed_loop
from rip_sim.jit import COMPILED

FLOOR = 2000.0
PARTS = (('controller step', 'supervisor.py', 'step'),
         ('plant advance (RK4)', 'plant.py', 'advance'),
         ('sensor sample', 'plant.py', 'measure'),
         ('reference sample', 'reference.py', 'sample'),
         ('controller construction (W0 fit)', 'supervisor.py', '__init__'))


def profile_one_run(duration: float) -> dict:
    setup = replace(SCENARIOS['swing-up'].setup, duration=duration)
    run_closed_loop(replace(setup, duration=5.0))   # warm: swing-up and balance kernels loaded
    profiler = cProfile.Profile()
    start = time.perf_counter()
    profiler.enable()
    run_closed_loop(setup)
    profiler.disable()
    wall = time.perf_counter() - start
    stats = pstats.Stats(profiler)
    text = io.StringIO()
    pstats.Stats(profiler, stream=text).sort_stats('tottime').print_stats(15)
    shares = {}
    for label, filename, function in PARTS:
        cum = sum(v[3] for k, v in stats.stats.items()
                  if k[0].endswith(filename) and k[2] == function)
        shares[label] = cum
    total = sum(v[2] for v in stats.stats.values())
    return {'wall_s': wall, 'sim_s': duration, 'profile_text': text.getvalue(),
            'cumulative_s': shares, 'profiled_total_s': total}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--draws', default='4')
    ap.add_argument('--duration', default='25')
    ap.add_argument('--workers', type=int, default=default_workers())
    ap.add_argument('--profile-duration', type=float, default=10.0)
    args = ap.parse_args()
    argv = ['scenario', 'sweep', 'swing-up', '--draws', args.draws, '--duration', args.duration,
            '--score-from', str(float(args.duration) - 20.0 if float(args.duration) > 20 else 0),
            '--rates', '100', '250', '1000', '--delays', '0', '1', '--spread', '0.2']
    plan = plan_sweep(build_parser().parse_args(argv))
    load_before = os.getloadavg()
    result, _ = execute(plan, args.workers, None, Progress(len(plan.tasks)))
    load_after = os.getloadavg()
    cpu_s = sum(c['wall_time_s'] for c in result['conditions'])
    print(f'rip {" ".join(argv[1:])}  (numba compiled: {COMPILED}, {args.workers} workers)')
    print(f'  {result["runs"]} runs, {result["sim_time_s"]:.0f} simulated s in '
          f'{result["wall_time_s"]:.1f} s wall: {result["sim_s_per_wall_s"]:.0f} sim s per wall s '
          f'(floor {FLOOR:g})')
    print(f'  loop time inside the runs (sum over workers): {cpu_s:.1f} s, '
          f'{result["sim_time_s"] / cpu_s:.0f} sim s per loop s per worker')
    print(f'  load average before {load_before[0]:.2f}, after {load_after[0]:.2f} '
          f'({os.cpu_count()} cores)')
    for c in result['conditions']:
        print(f'    {c["rate_hz"]:6g} Hz delay {c["delay_samples"]}: balanced '
              f'{c["balanced_fraction"]:.2f}, loop {c["sim_time_s"] / c["wall_time_s"]:.0f} '
              'sim s per s')
    prof = profile_one_run(args.profile_duration)
    print(f'\none run (swing-up, nominal, 1 kHz, {prof["sim_s"]:g} s) under cProfile: '
          f'{prof["wall_s"]:.2f} s wall ({prof["sim_s"] / prof["wall_s"]:.0f}x real time '
          'with the profiler on)')
    for label, cum in prof['cumulative_s'].items():
        print(f'  {label:34s} {cum:7.3f} s cumulative  '
              f'{100 * cum / prof["profiled_total_s"]:5.1f} %')
    print(prof['profile_text'])
    print(json.dumps({
        'runs': result['runs'], 'sim_time_s': result['sim_time_s'],
        'wall_time_s': result['wall_time_s'], 'sim_s_per_wall_s': result['sim_s_per_wall_s'],
        'floor_sim_s_per_wall_s': FLOOR, 'workers': args.workers,
        'loadavg_before': load_before[0], 'loadavg_after': load_after[0],
        'profile_run_x_real_time': prof['sim_s'] / prof['wall_s'],
        'profile_cumulative_s': prof['cumulative_s']}))


if __name__ == '__main__':
    main()
