# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip simulate`: open-loop simulation of a torque sequence, to compare the model with the rig.

Input CSV: header `time,torque` (s, N m), one row per input period, uniform time step.
Output CSV: `time,arm_angle,pendulum_angle,arm_velocity,pendulum_velocity`, one row per input
row: the state at that row's time, before its torque is applied. Floats are written in
shortest round-trip form, so the file holds exactly the numbers the integrator computed.

Every RK4 step is checked against two steps of half its length (rip_model.integrate,
step doubling); where they differ by more than 1 % of the state scale, or the state is not
finite, RK4 cannot follow that torque at that --dt: the command then writes nothing, says
at which time and by how much (exit code 2), and a smaller --dt or torque is needed.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from dataclasses import fields

from rip_bringup.assignments import parse_assignments
from rip_bringup.errors import InputFileError, RipToolError, UsageError
from rip_bringup.inputs import number, writable_file
from rip_bringup.paramcheck import check_parameter, suggestion
from rip_model.errors import IntegrationDivergedError
from rip_model.integrate import simulate_open_loop, substeps_per_period
from rip_model.params import PlantParams
from rip_msgs.names import PLANT_NODE

MAX_RK4_STEPS = 20_000_000   # about a minute of integration here


class SimulationDivergedError(RipToolError):
    """RK4 could not follow the torques at the step given: a step failed its check, or NaN/inf."""


OUTPUT_COLUMNS = ('time', 'arm_angle', 'pendulum_angle', 'arm_velocity', 'pendulum_velocity')
HANGING_AT_REST = (0.0, math.pi, 0.0, 0.0)


def read_torque_csv(path: str) -> tuple[list[float], list[float]]:
    """Read (times, torques) from a `time,torque` CSV; InputFileError names the first bad cell."""
    try:
        with open(path, newline='', encoding='utf-8') as handle:
            rows = list(csv.reader(handle))
    except OSError as exc:
        raise InputFileError(f'cannot read {path}: {exc.strerror}') from None
    except (UnicodeDecodeError, csv.Error) as exc:
        reason = 'not UTF-8 text' if isinstance(exc, UnicodeDecodeError) else str(exc)
        raise InputFileError(f'{path}: not a torque CSV ({reason}); expected a header '
                             '`time,torque` and rows of numbers') from None
    if not rows:
        raise InputFileError(f'{path} is empty: expected a header `time,torque`')
    header = [h.strip() for h in rows[0]]
    missing = [c for c in ('time', 'torque') if c not in header]
    if missing:
        raise InputFileError(f'{path}: missing column(s) {", ".join(missing)} in header {rows[0]}')
    it, iu = header.index('time'), header.index('torque')
    times, torques = [], []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        values = []
        for col, idx in (('time', it), ('torque', iu)):
            cell = row[idx].strip() if idx < len(row) else ''
            try:
                value = float(cell)
            except ValueError:
                raise InputFileError(f'{path}:{line}: {col} {cell!r} is not a number') from None
            if not math.isfinite(value):
                raise InputFileError(f'{path}:{line}: {col} is {cell}, expected a finite number')
            values.append(value)
        times.append(values[0])
        torques.append(values[1])
    if len(times) < 2:
        raise InputFileError(f'{path}: need at least two rows to know the time step')
    step = times[1] - times[0]
    if step <= 0.0:
        raise InputFileError(f'{path}:3: time must increase (step {step:g} s)')
    for k in range(1, len(times)):
        if abs((times[k] - times[k - 1]) - step) > 1e-6 * step + 1e-12:
            raise InputFileError(
                f'{path}:{k + 2}: non-uniform time step {times[k] - times[k - 1]:g} s '
                f'(first step {step:g} s)')
    return times, torques


def parse_state(text: str) -> tuple[float, float, float, float]:
    parts = text.split(',')
    try:
        values = tuple(float(v) for v in parts)
    except ValueError:
        raise UsageError(f'--x0 expects four numbers q1,q2,dq1,dq2, got {text!r}') from None
    if len(values) != 4 or not all(math.isfinite(v) for v in values):
        raise UsageError(f'--x0 expects four finite numbers q1,q2,dq1,dq2, got {text!r}')
    return values


def plant_params(overrides: dict[str, object]) -> PlantParams:
    known = {f.name for f in fields(PlantParams)}
    for key, value in overrides.items():
        if key not in known:
            raise UsageError(f'--set {key}: not a plant model parameter (P1..P7)'
                             + suggestion(key, known))
        check_parameter(PLANT_NODE, key, value, f'--set {key}')
    try:
        return PlantParams().with_values(**{k: float(v) for k, v in overrides.items()})
    except (TypeError, ValueError) as exc:
        raise UsageError(f'--set: {exc}') from None


def run_simulation(params: PlantParams, x0, times, torques, dt: float):
    """
    Return the states (rad, rad/s) for torques [N m] at `times` [s] in RK4 steps of dt [s].

    UsageError when the run would be too long; SimulationDivergedError, naming the time and
    the step-doubling difference, when RK4 cannot follow the torques at that step.
    """
    period = times[1] - times[0]
    steps = len(torques) * substeps_per_period(period, dt)
    if steps > MAX_RK4_STEPS:
        raise UsageError(f'{len(torques)} rows of {period:g} s in RK4 steps of {dt:g} s are '
                         f'{steps:.3g} steps, more than {MAX_RK4_STEPS:.0e}: use a coarser '
                         '--dt or a shorter CSV')
    try:
        return simulate_open_loop(params, x0, torques, period, dt, check=True)
    except IntegrationDivergedError as exc:
        raise SimulationDivergedError(
            f'the simulation diverged: {exc.what} at t = {times[exc.sample]:g} s (row '
            f'{exc.sample + 2}): {exc.detail} - use a smaller --dt or a smaller torque'
        ) from None


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        'simulate', help='open-loop simulation of a torque sequence (model vs. rig)',
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('torque_csv', help='input CSV with header time,torque (s, N m)')
    p.add_argument('--x0', default=None, metavar='q1,q2,dq1,dq2',
                   help='initial state in rad and rad/s (default: hanging at rest, 0,pi,0,0)')
    p.add_argument('--dt', type=number(0.0, 1.0, low_open=True, what='a time step in s'),
                   default=0.001,
                   help='RK4 step in s; the CSV time step must be a multiple of it '
                        '(default 0.001)')
    p.add_argument('--set', action='append', metavar='NAME=VALUE',
                   help='plant parameter override, e.g. --set P6=0.01 (P1..P7)')
    p.add_argument('--out', default='-', help='output CSV (default: standard output)')
    p.set_defaults(run=run)


def run(args) -> int:
    if args.out != '-':
        writable_file(args.out, '--out')
    times, torques = read_torque_csv(args.torque_csv)
    x0 = parse_state(args.x0) if args.x0 else HANGING_AT_REST
    params = plant_params(parse_assignments(args.set))
    states = run_simulation(params, x0, times, torques, args.dt)
    out = sys.stdout if args.out == '-' else open(args.out, 'w', newline='')
    try:
        writer = csv.writer(out, lineterminator='\n')
        writer.writerow(OUTPUT_COLUMNS)
        for t, x in zip(times, states):
            writer.writerow([repr(t)] + [repr(v) for v in x])
    finally:
        if out is not sys.stdout:
            out.close()
    return 0
