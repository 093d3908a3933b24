"""
Headless closed loop: the plant (RK4, fine step), the sensor model and the controller.

Timing, identical to the node graph in lock-step mode: at each control tick t_k = k T the
sensor samples the true state, the controller computes a torque from that sample and the
reference at t_k, and the plant integrates with that torque and the pendulum push in force
at t_k held until t_{k+1} (rip_sim.plant.PlantSimulator, the plant node's own stepping).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from rip_controller.errors import GainError
from rip_controller.gains import ControllerParams
from rip_controller.reference import ReferenceGenerator, ReferenceParams
from rip_controller.supervisor import Controller, Transition
from rip_sim.params import PlantParams
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams

HANGING = (0.0, math.pi, 0.0, 0.0)

# Recorded per control tick under the names rip_analysis.metrics and the bag analysis use:
# q1..dq2 are the true plant state at the tick, 'mode' the index into rip_msgs.names.MODES,
# the balance diagnostics are NaN outside BALANCE.
SERIES_FIELDS = ('time', 'q1', 'q2', 'dq1', 'dq2', 'q_d', 'torque', 'mode', 'y', 'e1', 'e2',
                 'F_hat', 'G_hat', 'Wf_norm', 'Wg_norm')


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


@dataclass
class ClosedLoopRun:
    setup: ClosedLoopSetup
    series: dict[str, np.ndarray]
    transitions: list[Transition] = field(default_factory=list)
    wall_time_s: float = 0.0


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
    """Simulate `setup`; its controller must run at the sensors' rate (see `synchronized`)."""
    if setup.controller.control_rate != setup.sensors.sample_rate:
        raise GainError(f'controller control_rate {setup.controller.control_rate:g} Hz differs '
                        f'from the loop\'s sample_rate {setup.sensors.sample_rate:g} Hz')
    plant = PlantSimulator(setup.plant, setup.sensors, setup.initial_state, setup.plant_dt)
    period = plant.period
    ticks = int(round(setup.duration / period))
    reference = ReferenceGenerator(setup.reference)
    controller = Controller(setup.controller)
    applied = None
    rows = np.full((ticks, len(SERIES_FIELDS)), np.nan)
    start = time.perf_counter()
    for k in range(ticks):
        t = k * period
        x = plant.state
        measured = plant.measure()
        ref = reference.sample(t)
        out = controller.step(t, measured, ref, period, applied)
        row = rows[k]
        row[0], row[1], row[2], row[3], row[4] = t, x[0], x[1], x[2], x[3]
        row[5], row[6], row[7] = ref[0], out.torque, out.mode.index
        if out.law is not None:
            law = out.law
            row[8], row[9], row[10], row[11], row[12] = law.y, law.e1, law.e2, law.F_hat, law.G_hat
        row[13], row[14] = out.weight_norms
        applied = out.torque
        plant.advance(applied, sum(p.at(t) for p in setup.pushes))
    wall = time.perf_counter() - start
    series = {name: rows[:, i] for i, name in enumerate(SERIES_FIELDS)}
    return ClosedLoopRun(setup, series, list(controller.transitions), wall)
