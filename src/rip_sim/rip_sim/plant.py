# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The simulated plant between two samples: true state, RK4 integration, sensor model.

Used by the plant node; the same ordering as the headless loop (rip_controller.closed_loop):
sample k measures the true state at t_k = k T, then the plant integrates to t_{k+1} with the
arm torque u and the pendulum torque d held over the period (zero-order hold), in RK4 steps
of plant_dt. T = 1 / sample_rate must be a whole multiple of plant_dt.
"""

from __future__ import annotations

import math

from rip_model.errors import ParameterError
from rip_model.integrate import rk4_step, substeps_per_period
from rip_model.params import PlantParams
from rip_sim.sensors import SensorModel, SensorParams


class PlantSimulator:
    """State (q1, q2, dq1, dq2) [rad, rad/s] of the simulated pendulum and its sensors."""

    def __init__(self, plant: PlantParams, sensors: SensorParams, initial_state,
                 plant_dt: float) -> None:
        state = tuple(float(v) for v in initial_state)
        if len(state) != 4 or not all(math.isfinite(v) for v in state):
            raise ParameterError('initial_state must be four finite numbers [q1, q2, dq1, dq2] '
                                 f'(rad, rad/s), got {list(initial_state)}')
        self.plant = plant
        self.sensor = SensorModel(sensors)
        self.period = sensors.sample_period
        # the sample stamps are whole nanoseconds, k period_ns: sample k's time is
        # k period_ns / 1e9 s in the node graph (a stamp) and in the headless loop alike
        self.period_ns = round(1e9 / sensors.sample_rate)
        self.substeps = substeps_per_period(self.period, plant_dt)
        self._h = self.period / self.substeps
        self.state = state
        self.ticks = 0   # sample periods integrated so far: the true state is at ticks * period

    def advance(self, torque: float, disturbance: float = 0.0) -> None:
        """Integrate one period, arm torque `torque` and pendulum `disturbance` [N m] held."""
        x = self.state
        for _ in range(self.substeps):
            x = rk4_step(self.plant, x, torque, disturbance, self._h)
        self.state = x
        self.ticks += 1

    def time_of(self, tick):
        """Return the time [s] of sample `tick` (an int or an array) as its stamp carries it."""
        return tick * self.period_ns / 1e9

    def measure(self) -> tuple[float, float, float, float]:
        """One sensor sample of the current true state (call once per sample period)."""
        return self.sensor.sample(self.state)
