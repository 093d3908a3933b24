# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip scenario list|run`: headless closed-loop scenarios that reproduce the paper.

The plant runs with RK4 at 1 kHz; the controller runs at its own rate through the sensor
model (rip_controller.closed_loop). `--set KEY=VALUE` takes the ROS parameter names of the
nodes: plant P1..P7 and sensor parameters (plant node), reference parameters (reference
node), controller parameters including the nominal model as model.P1..model.P7
(controller node). Metrics are defined in rip_studies.metrics.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace

from rip_bringup.errors import UsageError
from rip_bringup.exit_codes import ExitCode, not_met
from rip_bringup.inputs import scenario_run_inputs
from rip_studies.metrics import RunMetrics
from rip_studies.scenarios import SCENARIOS, apply_overrides, evaluate


def add_parser(subparsers) -> None:
    p = subparsers.add_parser('scenario', help='headless closed-loop scenarios (paper cases, rig, '
                                               'swing-up, uncertainty)',
                              description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='action', metavar='ACTION')
    sub.required = True
    lst = sub.add_parser('list',
                         help='list the scenarios, their set-up, scoring window and floors')
    lst.set_defaults(run=run_list)
    r = sub.add_parser('run', help='run one scenario and print its metrics')
    r.add_argument('name', help='scenario name (see `rip scenario list`)')
    r.add_argument('--json', action='store_true', help='print one JSON object')
    r.add_argument('--plot', metavar='DIR', help='write tracking.png and adaptation.png to DIR')
    r.add_argument('--duration', type=float, metavar='S', help='simulated time [s]')
    r.add_argument('--set', action='append', metavar='KEY=VALUE',
                   help='parameter override under its ROS name, e.g. --set k3=20 '
                        '--set amplitude=0.3 --set P5=0.6 --set model.P5=0.5')
    r.set_defaults(run=run_scenario)
    from rip_bringup.sweep import add_parser as add_sweep_parser   # rip scenario sweep
    add_sweep_parser(sub)


def run_list(args) -> int:
    for s in SCENARIOS.values():
        floors = ', '.join(str(f) for f in s.floors)
        print(f'{s.name:12s} {s.description}')
        print(f'{"":12s} {s.setup.duration:g} s, scored for t >= {s.score_from:g} s; '
              f'floors: {floors}')
    return 0


def run_scenario(args) -> int:
    scenario = SCENARIOS.get(args.name)
    if scenario is None:
        raise UsageError(f'unknown scenario {args.name!r}; known: {", ".join(SCENARIOS)}')
    setup = apply_overrides(scenario.setup, scenario_run_inputs(args))
    if args.duration is not None:
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise UsageError(f'--duration must be > 0 s, got {args.duration}')
        setup = replace(setup, duration=args.duration)
    result = evaluate(scenario, setup, args.plot)
    if args.json:
        json.dump(result, sys.stdout)
        sys.stdout.write('\n')
    else:
        print_table(result)
    return ExitCode.OK if result['passed'] else not_met('scenario run')


def print_table(result: dict) -> None:
    def fmt(v):
        if v is None:
            return '-'
        if isinstance(v, float):
            return f'{v:.4g}'
        return str(v)
    # every scalar metric of the run record, then the run's own wall time
    keys = [k for k in RunMetrics.names() if k not in ('score_from_s', 'time_in_mode_s')]
    keys.append('wall_time_s')
    print(f'scenario {result["scenario"]}  (scored for t >= {result["score_from_s"]:g} s)')
    for k in keys:
        if k in result:
            print(f'  {k:28s} {fmt(result[k])}')
    if 'worst_rms_e1_rad' in result:
        print(f'  {"balanced draws":28s} {result["balanced_draws"]}/{len(result["draws"])}'
              f'  (redrawn: {result["rejected_draws"]})')
    for floor, ok in result['floors'].items():
        print(f'  floor {floor:40s} {"ok" if ok else "NOT MET"}')
    for path in result.get('figures', []):
        print(f'  figure {path}')
