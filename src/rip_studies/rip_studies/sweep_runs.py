# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The work of a robustness sweep: the closed-loop runs of its tasks, one draw under one condition.

A task is one draw under one condition, its set-up made by rip_studies.sweep_axes
(condition_setup); run_task is its run and record, a pure function of the set-up, so a
process pool or a Dask worker (rip_studies.sweep_engines) gives the same result for the same
task.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rip_controller.closed_loop import ClosedLoopSetup, run_closed_loop
from rip_studies.metrics import BALANCE, closed_loop_metrics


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
    metrics = closed_loop_metrics(run, task.score_from)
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
