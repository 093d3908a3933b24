# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Headless closed loop: the plant (RK4, fine step), the sensor model and the controller.

Timing, identical to the node graph in lock-step mode: at each control tick t_k = k T the
sensor samples the true state, the controller computes a torque from that sample and the
reference at t_k, and the plant integrates with that torque and the pendulum push in force
at t_k held until t_{k+1} (rip_sim.plant.PlantSimulator, the plant node's own stepping).
t_k is the time the graph's stamps carry, k T_ns / 1e9 with T_ns the period in whole
nanoseconds (not k T in floating point): a time test such as the end of the hand-over blend
then falls on the same sample in both.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from rip_controller.errors import GainError
from rip_controller.gains import ControllerParams
from rip_controller.reference import ReferenceParams, trajectory_table
from rip_controller.supervisor import (EVENT_COLUMNS, EVENTS, STEP_EVENT_ROWS, Controller,
                                       Transition, controller_step)
from rip_core.jit import njit
from rip_model.dynamics import plant_rk4_kernel
from rip_model.effects import PlantEffects
from rip_model.params import PlantParams
from rip_model.pushes import PushParams, PushTrain
from rip_msgs.names import DIAGNOSTICS
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams, sample_kernel

HANGING = (0.0, math.pi, 0.0, 0.0)

# Recorded per control tick under the names rip_studies.metrics and the bag analysis use:
# q1..dq2 are the true plant state at the tick, 'mode' the index into rip_msgs.names.MODES,
# the controller's diagnostics (rip_msgs.names.DIAGNOSTICS, rows 8.. in that order) are NaN
# outside BALANCE.
SERIES_FIELDS = ('time', 'q1', 'q2', 'dq1', 'dq2', 'q_d', 'torque', 'mode', *DIAGNOSTICS)


@dataclass(frozen=True)
class PendulumPush:
    """A torque on the pendulum joint [N m] from `start` [s] for `duration` [s]."""

    start: float
    duration: float
    torque: float

    def at(self, t: float) -> float:
        return self.torque if self.start <= t < self.start + self.duration else 0.0


@dataclass(frozen=True)
class ClosedLoopSetup:
    plant: PlantParams = PlantParams()
    sensors: SensorParams = SensorParams()          # sample_rate is the control rate
    controller: ControllerParams = ControllerParams()
    reference: ReferenceParams = ReferenceParams()
    initial_state: tuple[float, float, float, float] = HANGING
    duration: float = 20.0                         # s
    plant_dt: float = 0.001                        # s, RK4 step
    pushes: tuple[PendulumPush, ...] = ()
    effects: PlantEffects = PlantEffects()          # the rig's effects on the true plant
    random_pushes: PushParams = PushParams()        # seeded by sensors.seed


@dataclass
class ClosedLoopRun:
    setup: ClosedLoopSetup
    series: dict[str, np.ndarray]
    transitions: list[Transition] = field(default_factory=list)
    wall_time_s: float = 0.0


def all_pushes(setup: ClosedLoopSetup) -> list[PendulumPush]:
    """Return the set-up's own pushes and its seeded random ones (rip_model.pushes)."""
    drawn = PushTrain(setup.random_pushes, setup.sensors.seed).schedule(setup.duration)
    return [*setup.pushes, *(PendulumPush(start, setup.random_pushes.push_duration, torque)
                             for start, torque in drawn)]


def synchronized(setup: ClosedLoopSetup) -> ClosedLoopSetup:
    """
    Return `setup` with the controller told the loop it runs in.

    control_rate = the sensors' sample_rate (the controller's own delay_samples is left as set:
    it may differ from the plant's on purpose).
    """
    if setup.controller.control_rate == setup.sensors.sample_rate:
        return setup
    return replace(setup, controller=setup.controller.with_values(
        control_rate=float(setup.sensors.sample_rate)))


def run_closed_loop(setup: ClosedLoopSetup) -> ClosedLoopRun:
    """
    Simulate `setup`; its controller must run at the sensors' rate (see `synchronized`).

    The whole loop runs compiled (`run_ticks`): the sensor kernel, the controller's own
    step (rip_controller.supervisor.controller_step) and the plant's RK4, with the reference,
    the pushes and the angle noise tabulated beforehand (none depends on the state).
    """
    if setup.controller.control_rate != setup.sensors.sample_rate:
        raise GainError(f'controller control_rate {setup.controller.control_rate:g} Hz differs '
                        f'from the loop\'s sample_rate {setup.sensors.sample_rate:g} Hz')
    plant = PlantSimulator(setup.plant, setup.sensors, setup.initial_state, setup.plant_dt,
                           setup.effects)
    period = plant.period
    ticks = int(round(setup.duration / period))
    controller = Controller(setup.controller)
    times = plant.time_of(np.arange(ticks))
    references = trajectory_table(setup.reference, times)
    pushes = np.zeros(ticks)
    for push in all_pushes(setup):
        pushes += np.where((push.start <= times) & (times < push.start + push.duration),
                           push.torque, 0.0)
    noise = plant.sensor.noise(ticks)
    sensors = setup.sensors
    columns = np.full((len(SERIES_FIELDS), ticks), np.nan)   # one contiguous row per field
    events = np.zeros((LOOP_EVENT_ROWS, EVENT_COLUMNS))
    x = np.array(plant.state)
    applied = math.nan
    k = 0
    start = time.perf_counter()
    while k < ticks:
        k, applied = run_ticks(k, ticks, period, plant.period_ns, columns, x,
                               np.array(setup.plant.as_tuple() + setup.effects.as_tuple()),
                               plant.substeps,
                               plant.period / plant.substeps, plant.sensor.state,
                               plant.sensor.queue, noise, sensors.counts_per_rev,
                               sensors.velocity_from_angles,
                               plant.sensor.alpha, 1.0 / sensors.sample_period,
                               sensors.arm_zero_offset, sensors.pendulum_zero_offset, references,
                               pushes, applied, *controller.arrays(events))
        controller.drain_events(events)
    wall = time.perf_counter() - start
    series = dict(zip(SERIES_FIELDS, columns))
    return ClosedLoopRun(setup, series, list(controller.transitions), wall)


LOOP_EVENT_ROWS = 256   # events the compiled loop collects before handing them over


@njit
def run_ticks(k, ticks, period, period_ns, columns, x, plant, substeps, h, sensor, queue, noise,
              counts_per_rev, velocity_from_angles, alpha, inverse_period, arm_offset,
              pendulum_offset, references, pushes, applied, gains, state, events, sent,
              commands, swing, online, weights, gain, cost, model, zero_offset):
    """
    Run ticks k.. of the loop (the module docstring's timing).

    Runs until `ticks` or until the event array is nearly full; returns (next tick, the
    torque applied last).
    """
    state[EVENTS] = 0.0
    P1, P2, P3, P4, P5, P6, P7 = (plant[0], plant[1], plant[2], plant[3], plant[4], plant[5],
                                  plant[6])
    coulomb_arm, coulomb_pendulum, stiction, deadzone, spring = (plant[7], plant[8], plant[9],
                                                                 plant[10], plant[11])
    while k < ticks and state[EVENTS] <= events.shape[0] - STEP_EVENT_ROWS:
        t = k * period_ns / 1e9
        m1, m2, m3, m4 = sample_kernel(sensor, queue, x[0], x[1], x[2], x[3], noise[k, 0],
                                       noise[k, 1], counts_per_rev, velocity_from_angles,
                                       alpha, inverse_period, arm_offset, pendulum_offset)
        ref = references[k]
        out = controller_step(gains, state, events, sent, commands, swing, online, weights,
                              gain, cost, model, zero_offset, t, m1, m2, m3, m4, ref[0],
                              ref[1], ref[2], period, applied)
        columns[0, k], columns[1, k], columns[2, k], columns[3, k], columns[4, k] = (
            t, x[0], x[1], x[2], x[3])
        columns[5, k], columns[6, k], columns[7, k] = ref[0], out[0], out[1]
        if out[2]:
            columns[8, k], columns[9, k], columns[10, k] = out[3], out[4], out[5]
            columns[11, k], columns[12, k] = out[6], out[7]
        columns[13, k], columns[14, k] = out[9], out[10]
        applied = out[0]
        q1, q2, w1, w2 = x[0], x[1], x[2], x[3]
        for _ in range(substeps):
            q1, q2, w1, w2 = plant_rk4_kernel(P1, P2, P3, P4, P5, P6, P7, coulomb_arm,
                                              coulomb_pendulum, stiction, deadzone, spring,
                                              q1, q2, w1, w2, applied, pushes[k], h)
        x[0], x[1], x[2], x[3] = q1, q2, w1, w2
        k += 1
    return k, applied
