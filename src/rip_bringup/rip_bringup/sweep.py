# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip scenario sweep`: a robustness study over seeded plant draws and a grid of conditions.

A condition is one point of the cartesian product of the axes given (control rate, delay,
P spread, angle noise, encoder counts, torque limit, reference type, balance law); an axis
not given keeps the scenario's value. Every condition runs the same `--draws` plants: draw i
scales each P_k of the (possibly --set) nominal plant by a factor in [1 - spread,
1 + spread], seeded from (--seed, i) alone, so draw i is the same plant under every condition
of that spread (rip_studies.sweep_plan). Draws that break the method's premises (singular M,
P3 <= P4) are redrawn and counted per condition. The controller keeps the nominal model.

Each axis (rip_studies.sweep_axes: one entry each, with how a condition's set-up takes its
value and the rules that couple them, e.g. the rig's velocity low-pass at the rate) has an
option listing its values; the noise generator of draw i is seeded from (--seed, i).

Runs go to a process pool on all cores (--workers N), or with --cluster ADDRESS to a Dask
distributed scheduler (rip_studies.sweep_engines: identical seeds give identical results on
either engine; a worker's death costs only its unfinished chunks). A lost scheduler, or no
worker for as long as --cluster's help states, ends the sweep with one line (how many runs
had finished) and exit code 2.
Exit code 1 when --require-balanced F is given and a condition balances less than F.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace

from rip_bringup.assignments import parse_assignments
from rip_bringup.errors import UsageError
from rip_bringup.exit_codes import ExitCode, not_met
from rip_controller.errors import RipControllerError
from rip_model.errors import ModelError
from rip_studies.scenarios import SCENARIOS, apply_overrides
from rip_studies.sweep_engines import WORKER_WAIT_S, SweepPlan, default_workers, execute
from rip_studies.sweep_axes import (AXES, AXES_LIST, SWEEP_AXES, Condition, condition_grid,
                                    condition_label, condition_labels, condition_setup,
                                    varying_axes)
from rip_studies.sweep_plan import draw_plant, sensor_seed
from rip_studies.sweep_runs import SweepTask

DEFAULT_SCENARIO = 'swing-up'
DEFAULT_DRAWS = 20
DEFAULT_SEED = 2024
# the --set names the sweep sets per condition -> the option to use instead
AXIS_KEYS = {**{key: axis.flag for axis in AXES_LIST for key in axis.owns}, 'seed': '--seed'}


# --- building the plan ----------------------------------------------------------------------

def _parse_axis(name: str, texts: list[str] | None, default) -> list:
    if texts is None:
        return [default]
    option = SWEEP_AXES[name]
    values = []
    for text in texts:
        try:
            value = option.kind(text)
        except ValueError:
            kind = 'a whole number' if option.kind is int else 'a number'
            raise UsageError(f'{option.flag}: {text!r} is not {kind}') from None
        if isinstance(value, float) and not math.isfinite(value):
            raise UsageError(f'{option.flag}: {text!r} is not a finite number')
        if not option.ok(value):
            raise UsageError(f'{option.flag}: {text!r} must be {option.expects}')
        if value in values:
            raise UsageError(f'{option.flag} lists {text} twice')
        values.append(value)
    return values


def _scalar(text: str | None, flag: str, kind=float, minimum=None):
    """Return a finite number from an option's text: > 0, or >= minimum when one is given."""
    if text is None:
        return None
    try:
        value = kind(text)
    except ValueError:
        raise UsageError(
            f'{flag}: {text!r} is not a {"whole " if kind is int else ""}number') from None
    if not math.isfinite(value) or (minimum is None and value <= 0) or (
            minimum is not None and value < minimum):
        bound = '> 0' if minimum is None else f'>= {minimum}'
        raise UsageError(f'{flag} must be {bound}, got {text}')
    return value


def plan_sweep(args) -> SweepPlan:
    name = args.scenario
    scenario = SCENARIOS.get(name)
    if scenario is None:
        raise UsageError(f'unknown scenario {name!r}; known: {", ".join(SCENARIOS)}')
    draws = _scalar(args.draws, '--draws', int, minimum=1)
    seed = _scalar(args.seed, '--seed', int, minimum=0)
    overrides = parse_assignments(args.set)
    for key in overrides:
        if key in AXIS_KEYS:
            raise UsageError(f'--set {key}: the sweep sets it per condition; use {AXIS_KEYS[key]}')
    base = apply_overrides(scenario.setup, overrides)
    duration = _scalar(args.duration, '--duration')
    if duration is not None:
        base = replace(base, duration=duration)
    score_from = scenario.score_from
    if args.score_from is not None:
        score_from = _scalar(args.score_from, '--score-from', minimum=0.0)
    if not score_from < base.duration:
        raise UsageError(f'the runs end at {base.duration:g} s, before the scoring window '
                         f'(t >= {score_from:g} s); give a longer --duration or a --score-from')
    axes = {a.name: _parse_axis(a.name, getattr(args, a.name), a.default(base))
            for a in AXES_LIST}
    for law in axes['law']:
        try:
            base.controller.with_values(law=law)
        except RipControllerError as exc:
            raise UsageError(f'--law {law}: {exc}') from None
    conditions = condition_grid(axes)
    setups = []
    for cond in conditions:
        try:
            setups.append(condition_setup(base, cond, set(overrides)))
        except (ModelError, RipControllerError) as exc:
            raise UsageError(f'condition ({condition_label(cond)}): {exc}') from None
    plants, rejected, factors = {}, {}, {}
    for spread in axes['spread']:
        drawn = [draw_plant(base.plant, spread, seed, i) for i in range(draws)]
        plants[spread] = [d.plant for d in drawn]
        rejected[spread] = sum(d.rejected for d in drawn)
        factors[spread] = [d.factors for d in drawn]
    tasks = []
    for ci, (cond, setup) in enumerate(zip(conditions, setups)):
        for i, plant in enumerate(plants[cond.spread]):
            task_setup = replace(setup, plant=plant,
                                 sensors=replace(setup.sensors, seed=sensor_seed(seed, i)))
            tasks.append(SweepTask(len(tasks), ci, i, task_setup, score_from))
    return SweepPlan(name, conditions, tasks, rejected, factors, draws, seed, base.duration,
                     score_from)


class Progress:
    """
    Runs done of a total, on stderr.

    A bar redrawn in place on a terminal, else a plain line at most every `interval` seconds
    (and at the end).
    """

    def __init__(self, total: int, stream=None, interval: float = 5.0, enabled: bool = True):
        self.total, self.done = total, 0
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.interval = interval if not self.tty else 0.1
        self.enabled = enabled
        self.start = time.perf_counter()
        self._shown = -math.inf

    def advance(self, n: int) -> None:
        self.done += n
        now = time.perf_counter()
        if self.enabled and (now - self._shown >= self.interval or self.done >= self.total):
            self._shown = now
            self._draw(now - self.start)

    def _draw(self, elapsed: float) -> None:
        frac = self.done / self.total if self.total else 1.0
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else math.nan
        text = f'{self.done}/{self.total} runs, {elapsed:.0f} s, eta {eta:.0f} s'
        if self.tty:
            width = 30
            bar = '#' * int(frac * width) + '-' * (width - int(frac * width))
            end = '\n' if self.done >= self.total else ''
            self.stream.write(f'\r[{bar}] {100 * frac:5.1f}% {text}\033[K{end}')
        else:
            self.stream.write(f'sweep: {text}\n')
        self.stream.flush()


# --- the command ----------------------------------------------------------------------------

def _fmt(v, scale=1.0, digits=3, none='-') -> str:
    if v is None:
        return none
    return f'{v * scale:.{digits}g}'


def print_table(result: dict) -> None:
    conds = result['conditions']
    varying = varying_axes([Condition(**{a: c[a] for a in AXES}) for c in conds])
    fixed = [a for a in AXES if a not in varying]
    heads = {a.name: a.head for a in AXES_LIST}
    print(f'sweep {result["scenario"]}: {result["draws_per_condition"]} draws per condition, '
          f'seed {result["seed"]}, {result["duration_s"]:g} s per run, scored for '
          f't >= {result["score_from_s"]:g} s; '
          + ', '.join(f'{heads[a]} {conds[0][a]}' for a in fixed))
    cols = [heads[a] for a in varying] + ['draws', 'balanced', 'swing-up p50/p95 s',
                                          'rms e1 p50/p95 rad', 'sat % p50', 'max|q1|',
                                          'rejected']
    rows = []
    for c in conds:
        never = 'never' if c['never_caught_draws'] else '-'
        rows.append([str(c[a]) if not isinstance(c[a], float) else f'{c[a]:g}'
                     for a in varying] + [
            str(c['draws']),
            f'{100 * c["balanced_fraction"]:.0f}%',
            f'{_fmt(c["swing_up_time_p50_s"], none=never)}/'
            f'{_fmt(c["swing_up_time_p95_s"], none=never)}',
            f'{_fmt(c["rms_e1_p50_rad"])}/{_fmt(c["rms_e1_p95_rad"])}',
            _fmt(c['saturation_fraction_p50'], 100.0, 2),
            _fmt(c['max_abs_q1_rad']),
            str(c['rejected_draws'])])
    widths = [max(len(col), *(len(r[i]) for r in rows)) for i, col in enumerate(cols)]
    print('  '.join(col.rjust(w) for col, w in zip(cols, widths)))
    for r in rows:
        print('  '.join(v.rjust(w) for v, w in zip(r, widths)))
    print(f'{result["runs"]} runs, {result["sim_time_s"]:.0f} simulated s in '
          f'{result["wall_time_s"]:.1f} s wall ({result["sim_s_per_wall_s"]:.0f} sim s per '
          f'wall s, {result["engine"]})')


def add_parser(subparsers) -> None:
    """Register `sweep` under the `rip scenario` actions."""
    p = subparsers.add_parser('sweep', help='robustness sweep: seeded plant draws x rates, '
                                            'delays, noise, counts, torque limits, references, '
                                            'laws',
                              description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    # A malformed option value: one line on stderr and exit code 2, not the usage dump.
    p.error = lambda message: p.exit(2, f'rip scenario sweep: error: {message}\n')
    p.add_argument('scenario', nargs='?', default=DEFAULT_SCENARIO,
                   help=f'base scenario (default {DEFAULT_SCENARIO})')
    p.add_argument('--draws', default=str(DEFAULT_DRAWS), metavar='N',
                   help=f'seeded plant draws per condition (default {DEFAULT_DRAWS})')
    for axis in AXES_LIST:
        p.add_argument(axis.flag, dest=axis.name, nargs='+', action='extend', metavar='V',
                       help=axis.help + ('' if axis.apply is None
                                         else " (default: the scenario's)"))
    p.add_argument('--duration', metavar='S', help="simulated time per run [s] (default: the "
                                                   "scenario's)")
    p.add_argument('--score-from', metavar='S', help="start of the scoring window [s] (default: "
                                                     "the scenario's)")
    p.add_argument('--seed', default=str(DEFAULT_SEED), metavar='S',
                   help=f'seed of the draws (default {DEFAULT_SEED}, the uncertainty scenario\'s)')
    p.add_argument('--workers', metavar='N', help='worker processes (default: all cores)')
    p.add_argument('--cluster', metavar='ADDRESS',
                   help='run on the Dask distributed scheduler at ADDRESS (tcp://host:port); '
                        'a lost scheduler, or no worker for '
                        f'{WORKER_WAIT_S:g} s, ends the sweep with exit code 2')
    p.add_argument('--require-balanced', metavar='F',
                   help='exit code 1 if a condition balances in less than this fraction')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--plot', metavar='DIR', help='write the sweep figures to DIR')
    p.add_argument('--set', action='append', metavar='KEY=VALUE',
                   help='parameter override as in `rip scenario run` (P1..P7 set the nominal '
                        'plant the draws scale)')
    p.set_defaults(run=run_sweep)


def run_sweep(args) -> int:
    workers = _scalar(args.workers, '--workers', int, minimum=1) or default_workers()
    required = None
    if args.require_balanced is not None:
        required = _scalar(args.require_balanced, '--require-balanced', minimum=0.0)
        if required > 1.0:
            raise UsageError(f'--require-balanced must be in [0, 1], got {args.require_balanced}')
    plan = plan_sweep(args)
    progress = Progress(len(plan.tasks))
    result, per_condition = execute(plan, workers, args.cluster, progress)
    if args.plot:
        from rip_studies.sweep_plots import write_sweep_figures
        labels = condition_labels(plan.conditions)
        result['figures'] = [str(p) for p in write_sweep_figures(
            result['conditions'], per_condition, labels, args.plot,
            f'rip scenario sweep {plan.scenario}')]
    if args.json:
        json.dump(result, sys.stdout)
        sys.stdout.write('\n')
    else:
        print_table(result)
        for path in result.get('figures', []):
            print(f'figure {path}')
    if required is not None:
        low = [c for c, cond in zip(result['conditions'], plan.conditions)
               if c['balanced_fraction'] < required]
        if low:
            print(f'rip scenario sweep: {len(low)} condition(s) balanced in less than '
                  f'{required:g}: ' + '; '.join(
                      f'{condition_label(cond)}: {c["balanced_fraction"]:.3g}'
                      for c, cond in zip(result['conditions'], plan.conditions)
                      if c['balanced_fraction'] < required), file=sys.stderr)
            return not_met('scenario sweep')
    return ExitCode.OK
