# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The headless closed-loop scenarios that reproduce the paper, and how one is run and judged.

A Scenario is a set-up (rip_controller.closed_loop.ClosedLoopSetup: plant, sensor profile,
reference, controller, initial state, pushes), a scoring window and floors on the metrics of
rip_studies.metrics. apply_overrides routes KEY=VALUE under the nodes' ROS parameter names
(plant P1..P7 and sensor parameters, reference parameters, controller parameters with the
nominal model as model.P1..model.P7) to the part of the set-up that takes it; evaluate runs a
set-up (RK4 at 1 kHz, the controller at its own rate through the sensor model) and checks
the floors. `rip scenario list|run` (rip_bringup.scenario) is the command-line front.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from rip_controller.closed_loop import (ClosedLoopSetup, PendulumPush, run_closed_loop,
                                        synchronized)
from rip_controller.errors import RipControllerError
from rip_controller.gains import ControllerParams
from rip_controller.reference import ReferenceParams
from rip_model.errors import ModelError
from rip_model.effects import PlantEffects
from rip_model.params import PlantParams
from rip_model.pushes import PushParams
from rip_sim.sensors import SensorParams, rig_sensors
from rip_studies.errors import OverrideError
from rip_studies.metrics import RunMetrics, closed_loop_metrics, finite_or_none
from rip_studies.sweep_plan import uncertain_plants

IDEAL_1KHZ = SensorParams(sample_rate=1000.0)
RIG_100HZ = rig_sensors(100.0)
RIG_1KHZ = rig_sensors(1000.0)     # the differenced velocity low-passed (rip_sim.sensors)
NEAR_UPRIGHT = (0.0, 0.1, 0.0, 0.0)
NEAR_HANGING = (0.0, math.pi - 0.01, 0.0, 0.0)
UNCERTAINTY_DRAWS = 20
UNCERTAINTY_RANGE = (0.7, 1.3)


@dataclass(frozen=True)
class Floor:
    """A requirement on a metric: `metric op value` (op is '<=' or '==')."""

    metric: str                   # one of rip_studies.metrics.RunMetrics.names()
    op: str
    value: object

    def __post_init__(self) -> None:
        if self.metric not in RunMetrics.names():
            raise ValueError(f'a floor on {self.metric!r}: not a metric '
                             f'({", ".join(RunMetrics.names())})')
        if self.op not in ('<=', '=='):
            raise ValueError(f'a floor compares with <= or ==, not {self.op!r}')

    def check(self, metrics: dict) -> bool:
        got = metrics.get(self.metric)
        if got is None:
            return False
        return got <= self.value if self.op == '<=' else got == self.value

    def __str__(self) -> str:
        return f'{self.metric} {self.op} {self.value}'


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    setup: ClosedLoopSetup
    score_from: float
    floors: tuple[Floor, ...]
    uncertainty_draws: int = 0     # > 0: plant P_i scaled by seeded factors, that many runs


PAPER_CASE1 = ClosedLoopSetup(sensors=IDEAL_1KHZ, initial_state=NEAR_UPRIGHT, duration=20.0,
                              reference=ReferenceParams(type='sine', amplitude=0.5, frequency=1.0))
BALANCED = Floor('balanced', '==', True)

SCENARIOS = {s.name: replace(s, setup=synchronized(s.setup)) for s in (
    Scenario('paper-case1', 'start q2 = 0.1 rad, q_d = 0.5 sin(t), ideal sensors, control 1 kHz',
             PAPER_CASE1, 5.0,
             (BALANCED, Floor('rms_e1_rad', '<=', 0.06), Floor('max_abs_q2_rad', '<=', 0.03))),
    Scenario('paper-case2', 'paper-case1 + 0.05 N m on the pendulum for 0.5 s at t = 8 s, '
             'angle noise sigma 0.002 rad',
             replace(PAPER_CASE1, sensors=replace(IDEAL_1KHZ, angle_noise_std=0.002),
                     pushes=(PendulumPush(start=8.0, duration=0.5, torque=0.05),)),
             5.0, (BALANCED, Floor('max_abs_q2_rad', '<=', 0.2))),
    Scenario('rig-100hz', '4000 counts/rev encoders, velocities from counts, control 100 Hz, '
             'u_max 1 N m, q_d = 0.5 sin(0.5 t)',
             replace(PAPER_CASE1, sensors=RIG_100HZ, duration=60.0,
                     reference=ReferenceParams(type='sine', amplitude=0.5, frequency=0.5)),
             10.0, (BALANCED, Floor('rms_e1_rad', '<=', 0.05))),
    Scenario('swing-up', 'start hanging at rest (0.01 rad offset), u_max 1 N m, rig encoders '
             'at 1 kHz, then q_d = 0.5 sin(t)',
             replace(PAPER_CASE1, sensors=RIG_1KHZ, initial_state=NEAR_HANGING, duration=40.0),
             20.0, (BALANCED, Floor('swing_up_time_s', '<=', 10.0))),
    Scenario('uncertainty', f'paper-case1 with each plant P_i scaled by an independent factor '
             f'in {list(UNCERTAINTY_RANGE)}, {UNCERTAINTY_DRAWS} seeded draws; the controller '
             'keeps the nominal model and its default gains (the true G at upright is off by '
             'up to 10x)',
             PAPER_CASE1, 5.0, (BALANCED,), uncertainty_draws=UNCERTAINTY_DRAWS),
    Scenario('fast-sine', 'paper-case1 with q_d = 0.5 sin(1.5 t) (the paper\'s case 3)',
             replace(PAPER_CASE1, reference=ReferenceParams(type='sine', amplitude=0.5,
                                                            frequency=1.5)),
             5.0, (BALANCED,)),
)}


def apply_overrides(setup: ClosedLoopSetup, overrides: dict[str, object]) -> ClosedLoopSetup:
    """Route each KEY=VALUE to the plant, effects, pushes, sensor, reference or controller."""
    groups = {'plant': {}, 'effects': {}, 'pushes': {}, 'sensors': {}, 'reference': {},
              'controller': {}}
    names = {
        'plant': {f.name for f in fields(PlantParams)},
        'effects': {f.name for f in fields(PlantEffects)},
        'pushes': {f.name for f in fields(PushParams)},
        'sensors': {f.name for f in fields(SensorParams)},
        'reference': {f.name for f in fields(ReferenceParams)},
        'controller': {f.name for f in fields(ControllerParams)} - {'model'},
    }
    for key, value in overrides.items():
        targets = [g for g, known in names.items() if key in known]
        if not targets and key.startswith('model.'):
            targets = ['controller']
        if not targets:
            raise OverrideError(f'unknown parameter {key!r}: not a plant, plant effect, push, '
                                'sensor, reference or controller parameter')
        for target in targets:   # delay_samples: the plant's delay and the controller's
            groups[target][key] = value
    try:
        plant = setup.plant.with_values(**{k: float(v) for k, v in groups['plant'].items()})
        effects = replace(setup.effects, **{k: float(v) for k, v in groups['effects'].items()})
        pushes = replace(setup.random_pushes,
                         **{k: float(v) for k, v in groups['pushes'].items()})
        sensors = replace(setup.sensors, **groups['sensors'])
        reference = replace(setup.reference, **groups['reference'])
        controller = setup.controller.with_values(**groups['controller'])
    except (ModelError, RipControllerError, TypeError, ValueError) as exc:
        raise OverrideError(f'--set: {exc}') from None
    return synchronized(replace(setup, plant=plant, effects=effects, random_pushes=pushes,
                                sensors=sensors, reference=reference, controller=controller))


def evaluate(scenario: Scenario, setup: ClosedLoopSetup, plot_dir: str | None = None) -> dict:
    """Run the scenario with `setup`; the JSON-ready result."""
    if not scenario.uncertainty_draws:
        run = run_closed_loop(setup)
        result = {'scenario': scenario.name}
        result.update(closed_loop_metrics(run, scenario.score_from).as_dict())
        result['wall_time_s'] = run.wall_time_s
        result['transitions'] = [
            {'time_s': tr.time, 'from': tr.source.value, 'to': tr.target.value,
             'reason': tr.reason}
            for tr in run.transitions]
        if plot_dir:
            from rip_studies.plots import write_figures
            result['figures'] = [str(p) for p in write_figures(run.series, plot_dir,
                                                               f'rip scenario {scenario.name}')]
    else:
        plants, rejected = uncertain_plants(setup.plant, scenario.uncertainty_draws)
        metrics, draws = [], []
        for i, (plant, factors) in enumerate(plants):
            run = run_closed_loop(replace(setup, plant=plant))
            m = closed_loop_metrics(run, scenario.score_from)
            metrics.append(m)
            draws.append({**m.as_dict(), 'wall_time_s': run.wall_time_s, 'draw': i,
                          'factors': [round(float(f), 4) for f in factors]})
            if plot_dir and i == 0:
                from rip_studies.plots import write_figures
                write_figures(run.series, plot_dir, f'rip scenario {scenario.name}, draw 0')
        rms = [m.rms_e1_rad for m in metrics]
        result = {
            'scenario': scenario.name,
            'balanced': all(m.balanced for m in metrics),
            'balanced_draws': sum(m.balanced for m in metrics),
            'swing_up_time_s': None,
            'score_from_s': scenario.score_from,
            'rms_e1_rad': max(rms),
            'worst_rms_e1_rad': max(rms),
            'median_rms_e1_rad': float(np.median(rms)),
            'max_abs_q2_rad': max(m.max_abs_q2_rad for m in metrics),
            'max_abs_u_Nm': max(m.max_abs_u_Nm for m in metrics),
            'rms_u_Nm': max(m.rms_u_Nm for m in metrics),
            'sim_time_s': sum(m.sim_time_s for m in metrics),
            'wall_time_s': sum(d['wall_time_s'] for d in draws),
            'rejected_draws': rejected,
            'draws': draws,
        }
    result['floors'] = {str(f): f.check(result) for f in scenario.floors}
    result['passed'] = all(result['floors'].values())
    return finite_or_none(result)
