# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""N consecutive lock-step recordings: is every one complete and reproduced?

    python benchmarks/lockstep_repeat.py [--runs N] [--duration S] [--keep DIR]
                                         [--fresh-clone REPO [--branch B]]

Each run is what a user types: `rip launch sim --lockstep --duration S --record BAG`, then
`rip bag analyze BAG --json` and `rip bag rerun BAG --json`. Per run it prints the command
coverage, whether the bag is complete (rip_bag.completeness), whether the rerun reproduced
every command, and the largest difference of the time in each mode and the swing-up time
from the headless run of the same set-up (rip_controller.closed_loop, in samples of 1 ms).
With --fresh-clone REPO each run is made as a new user makes it: `git clone` of REPO (a
path or URL; --branch B) into a new directory, `source scripts/bootstrap` there (a new
.venv, the project's caches empty: no numba cache, no __pycache__, no bags), and the three
commands with that clone's .venv; pip's own download cache and wheel sources are whatever
the machine has. The time of the clone + bootstrap is printed per run. Without it every run
uses this checkout's environment (a warm numba cache after the first run).
Last line: JSON with the counts. Use a domain of its own (ROS_DOMAIN_ID) and, where
possible, a private network namespace, as scripts/test does.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_studies.metrics import run_metrics

RIP = [sys.executable, '-m', 'rip_bringup.cli']
SAMPLE_S = 0.001


def _json(rip: list[str], *args: str) -> tuple[int, dict]:
    result = subprocess.run([*rip, 'bag', *args, '--json'], capture_output=True, text=True,
                            timeout=600)
    return result.returncode, (json.loads(result.stdout) if result.stdout.strip() else {})


def fresh_clone(repo: str, branch: str | None, into: Path) -> list[str]:
    """Clone repo into `into` and bootstrap it; the clone's `rip` as an argv prefix."""
    subprocess.run(['git', 'clone', '--quiet', *(['--branch', branch] if branch else []),
                    repo, str(into)], check=True, timeout=600)
    subprocess.run(['bash', '-c', 'source scripts/bootstrap'], cwd=into, check=True,
                   timeout=1800)
    return [str(into / '.venv' / 'bin' / 'python'), '-m', 'rip_bringup.cli']


def mode_lag_samples(got: dict, headless: dict) -> float:
    """Largest |difference| of swing-up time and time in each mode, in samples."""
    diffs = [abs(got['time_in_mode_s'][m] - headless['time_in_mode_s'][m])
             for m in headless['time_in_mode_s']]
    if headless['swing_up_time_s'] is not None and got.get('swing_up_time_s') is not None:
        diffs.append(abs(got['swing_up_time_s'] - headless['swing_up_time_s']))
    return max(diffs) / SAMPLE_S


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--runs', type=int, default=20)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--keep', metavar='DIR', help='keep the bags in DIR')
    parser.add_argument('--fresh-clone', metavar='REPO', help='each run in a new clone of '
                        'REPO with a new .venv and empty caches (removed after the run)')
    parser.add_argument('--branch', help='the branch to clone (default: REPO\'s HEAD)')
    args = parser.parse_args()
    headless = run_metrics(run_closed_loop(ClosedLoopSetup(duration=args.duration)).series,
                           0.0, 1.0).as_dict()
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix='lockstep_'))
    counts = {'runs': args.runs, 'launch_ok': 0, 'complete': 0, 'coverage_1': 0,
              'reproduced': 0, 'modes_within_one_sample': 0}
    worst_lag = 0.0
    for k in range(args.runs):
        bag = root / f'run{k:02d}'
        rip, setup = RIP, ''
        if args.fresh_clone:
            started = time.monotonic()
            rip = fresh_clone(args.fresh_clone, args.branch, root / f'clone{k:02d}')
            setup = f'clone + bootstrap {time.monotonic() - started:5.1f} s, '
        started = time.monotonic()
        launch = subprocess.run([*rip, 'launch', 'sim', '--lockstep', '--duration',
                                 str(args.duration), '--record', str(bag)],
                                capture_output=True, text=True, timeout=600)
        wall = time.monotonic() - started
        _, got = _json(rip, 'analyze', str(bag))
        code, rerun = _json(rip, 'rerun', str(bag))
        coverage = got.get('loop_timing', {}).get('command_coverage')
        complete = got.get('recording', {}).get('complete', False)
        lag = mode_lag_samples(got, headless) if 'time_in_mode_s' in got else float('inf')
        worst_lag = max(worst_lag, lag)
        counts['launch_ok'] += launch.returncode == 0
        counts['complete'] += bool(complete)
        counts['coverage_1'] += coverage == 1.0
        counts['reproduced'] += code == 0 and bool(rerun.get('reproduced'))
        counts['modes_within_one_sample'] += lag <= 1.0 + 1e-9
        print(f'run {k + 1:2d}: {setup}launch exit {launch.returncode}, {wall:5.1f} s wall, '
              f'coverage {coverage}, complete {complete}, rerun '
              f'{"reproduced" if rerun.get("reproduced") else "NOT reproduced"} '
              f'({rerun.get("compared")} of {rerun.get("expected")} compared), mode times '
              f'off by {lag:.1f} samples', flush=True)
        if got.get('recording', {}).get('problems'):
            print('        ' + '; '.join(got['recording']['problems']), flush=True)
        if args.fresh_clone:   # 0.7 GB each with its .venv; the bag stays in `root`
            shutil.rmtree(root / f'clone{k:02d}')
    print(json.dumps({**counts, 'duration_s': args.duration, 'worst_mode_lag_samples': worst_lag,
                      'bags': str(root)}))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
