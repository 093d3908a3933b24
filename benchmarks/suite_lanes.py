# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""How long each lane of the test suite takes here, and whether it passes.

    python benchmarks/suite_lanes.py [--lanes unit lockstep realtime wallclock slow] [--hogs N]
                                     [--env NAME=VALUE ...]

Each lane is `scripts/test -q -m LANE` (tests/conftest.py names the lanes): one pytest run
of one lane, one test at a time, as a user runs a lane (the whole suite's `scripts/test`
runs all but realtime on every core instead), the lanes one after another. --hogs N keeps
N busy-loop processes running beside the whole measurement, --env sets a variable for the
runs (e.g. OPENBLAS_CORETYPE=Haswell, or GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2 for
the libm of a CPU without FMA). Per lane:
wall time, pytest's own closing line, the exit code. The fast lane's floor is the unit
lane within 120 s. Last line: JSON with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LANES = ('unit', 'lockstep', 'realtime', 'wallclock', 'slow')
FAST_LANE_FLOOR_S = 120.0
HOG = 'while True:\n    pass\n'
SUMMARY = re.compile(r'^=* ?(\d+ (passed|failed).*) in [\d.]+s')


def run_lane(lane: str, env: dict[str, str]) -> dict:
    start = time.monotonic()
    done = subprocess.run([str(ROOT / 'scripts' / 'test'), '-q', '-m', lane, '-p',
                           'no:cacheprovider'], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=3600)
    wall = time.monotonic() - start
    summary = next((m.group(1) for line in reversed(done.stdout.splitlines())
                    if (m := SUMMARY.match(line.strip()))), None)
    return {'lane': lane, 'wall_s': round(wall, 1), 'exit_code': done.returncode,
            'summary': summary, 'load': round(os.getloadavg()[0], 2)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--lanes', nargs='+', default=list(LANES), choices=LANES)
    parser.add_argument('--hogs', type=int, default=0)
    parser.add_argument('--env', nargs='*', default=[], metavar='NAME=VALUE')
    args = parser.parse_args()
    env = dict(os.environ)
    for item in args.env:
        name, equals, value = item.partition('=')
        if not equals or not name:
            parser.error(f'--env {item!r}: expected NAME=VALUE')
        env[name] = value
    hogs = [subprocess.Popen([sys.executable, '-c', HOG]) for _ in range(args.hogs)]
    try:
        lanes = []
        for lane in args.lanes:
            lanes.append(run_lane(lane, env))
            row = lanes[-1]
            print(f'{lane:9s} {row["wall_s"]:7.1f} s  exit {row["exit_code"]}  '
                  f'{row["summary"]}  (load {row["load"]})', flush=True)
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait()
    unit = next((row for row in lanes if row['lane'] == 'unit'), None)
    print(json.dumps({'benchmark': 'suite_lanes', 'hogs': args.hogs, 'env': args.env,
                      'lanes': lanes, 'total_wall_s': round(sum(r['wall_s'] for r in lanes), 1),
                      'all_passed': all(r['exit_code'] == 0 for r in lanes),
                      'fast_lane_floor_s': FAST_LANE_FLOOR_S,
                      'fast_lane_met': None if unit is None
                      else unit['exit_code'] == 0 and unit['wall_s'] <= FAST_LANE_FLOOR_S}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
