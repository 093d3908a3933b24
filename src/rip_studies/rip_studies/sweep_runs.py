# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The work of a robustness sweep: one condition's set-up and the closed-loop runs of its draws.

condition_setup applies a condition (rip_studies.sweep_plan.Condition) to a scenario's set-up
with the sensor rules `rip scenario sweep --help` states (rip_bringup.sweep: the command
and its plan; rip_studies.sweep_engines: where the runs go); run_task is one run and its
metrics, a pure function of its set-up, so a process pool or a Dask worker gives the same
result for the same task.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_model.integrate import substeps_per_period
from rip_sim.sensors import rig_velocity_cutoff_hz
from rip_studies.metrics import BALANCE, run_metrics
from rip_studies.sweep_plan import Condition


@dataclass(frozen=True)
class SweepTask:
    task_id: int
    condition: int        # index into the condition list
    draw: int             # draw index
    setup: ClosedLoopSetup
    score_from: float


@dataclass(frozen=True)
class SweepRun:
    """
    One run of a sweep: which task it was and what it gave.

    caught: the mode reached BALANCE at all; max_abs_q1_rad over the whole run; the other
    metrics as rip_studies.metrics.RunMetrics defines them; wall_time_s the run's own.
    """

    task_id: int
    condition: int
    draw: int
    balanced: bool
    caught: bool
    swing_up_time_s: float | None
    rms_e1_rad: float | None
    saturation_fraction: float | None
    max_abs_q1_rad: float | None
    sim_time_s: float
    wall_time_s: float


def run_task(task: SweepTask) -> SweepRun:
    """Run one closed loop and return its record."""
    run = run_closed_loop(task.setup)
    metrics = run_metrics(run.series, task.score_from, task.setup.controller.u_max)
    q1 = np.asarray(run.series['q1'])
    return SweepRun(
        task_id=task.task_id, condition=task.condition, draw=task.draw,
        balanced=metrics.balanced,
        caught=bool(np.any(np.asarray(run.series['mode']) == BALANCE)),
        swing_up_time_s=metrics.swing_up_time_s, rms_e1_rad=metrics.rms_e1_rad,
        saturation_fraction=metrics.saturation_fraction,
        max_abs_q1_rad=float(np.max(np.abs(q1))) if len(q1) else None,
        sim_time_s=metrics.sim_time_s, wall_time_s=run.wall_time_s)


def run_chunk(tasks: list[SweepTask]) -> list[SweepRun]:
    return [run_task(t) for t in tasks]


def condition_setup(base: ClosedLoopSetup, cond: Condition,
                    user_keys: set[str]) -> ClosedLoopSetup:
    """Return the set-up of `cond` (nominal plant; the draws replace it)."""
    sensors = replace(base.sensors, sample_rate=cond.rate_hz, delay_samples=cond.delay_samples,
                      angle_noise_std=cond.noise_std_rad, counts_per_rev=cond.counts_per_rev)
    if 'velocity_from_angles' not in user_keys and cond.counts_per_rev > 0:
        sensors = replace(sensors, velocity_from_angles=True)
    if 'velocity_cutoff_hz' not in user_keys and sensors.velocity_from_angles:
        sensors = replace(sensors, velocity_cutoff_hz=rig_velocity_cutoff_hz(cond.rate_hz))
    changes = {'u_max': cond.u_max_Nm, 'swing_u_max': min(base.controller.swing_u_max,
                                                          cond.u_max_Nm), 'law': cond.law,
               'control_rate': float(cond.rate_hz), 'delay_samples': cond.delay_samples}
    controller = base.controller.with_values(**changes)
    substeps_per_period(sensors.sample_period, base.plant_dt)
    return replace(base, sensors=sensors, controller=controller,
                   reference=replace(base.reference, type=cond.reference))
