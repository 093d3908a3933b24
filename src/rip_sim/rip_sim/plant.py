# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The simulated plant between two samples: true state, RK4 integration, sensor model.

Used by the plant node; the same ordering as the headless loop (rip_controller.closed_loop):
sample k measures the true state at t_k = k T, then the plant integrates to t_{k+1} with the
arm torque u and the pendulum torque d held over the period (zero-order hold), in RK4 steps
of plant_dt. T = 1 / sample_rate must be a whole multiple of plant_dt. The plant is the true
one: eq. (1) with the rig's effects (rip_model.effects; none by default); where its dry
friction is too stiff for plant_dt (rip_model.effects.friction_step_limit) the period is cut
into as many more equal steps as it needs.
"""

from __future__ import annotations

import math

from rip_model.errors import ParameterError
from rip_model.effects import PlantEffects, friction_step_limit
from rip_model.integrate import plant_rk4_step, substeps_per_period
from rip_model.params import PlantParams
from rip_model.pushes import PushParams, PushTrain
from rip_sim.sensors import SensorModel, SensorParams


class PlantSimulator:
    """State (q1, q2, dq1, dq2) [rad, rad/s] of the simulated pendulum and its sensors."""

    def __init__(self, plant: PlantParams, sensors: SensorParams, initial_state,
                 plant_dt: float, effects: PlantEffects = PlantEffects(),
                 pushes: PushParams = PushParams()) -> None:
        state = tuple(float(v) for v in initial_state)
        if len(state) != 4 or not all(math.isfinite(v) for v in state):
            raise ParameterError('initial_state must be four finite numbers [q1, q2, dq1, dq2] '
                                 f'(rad, rad/s), got {list(initial_state)}')
        self.pushes = PushTrain(pushes, sensors.seed)   # seeded random pushes, if any
        self.sensor = SensorModel(sensors)
        self.period = sensors.sample_period
        # the sample stamps are whole nanoseconds, k period_ns: sample k's time is
        # k period_ns / 1e9 s in the node graph (a stamp) and in the headless loop alike
        self.period_ns = round(1e9 / sensors.sample_rate)
        self._plant_dt_substeps = substeps_per_period(self.period, plant_dt)
        self.set_model(plant, effects)
        self.state = state
        self.ticks = 0   # sample periods integrated so far: the true state is at ticks * period

    def set_model(self, plant: PlantParams, effects: PlantEffects) -> None:
        """Take a new true plant (a live parameter change): its RK4 steps follow from it."""
        substeps = self._plant_dt_substeps
        limit = friction_step_limit(plant, effects)
        if self.period / substeps > limit:   # shorter steps where dry friction needs them
            substeps = math.ceil(self.period / limit)
        self.plant, self.effects, self.substeps = plant, effects, substeps
        self._h = self.period / substeps

    def advance(self, torque: float, disturbance: float = 0.0) -> None:
        """
        Integrate one period, arm torque `torque` and pendulum `disturbance` [N m] held.

        The random pushes in force at the period's start add to the disturbance.
        """
        if self.pushes.params.push_rate > 0.0:
            disturbance = disturbance + self.pushes.torque_at(self.time_of(self.ticks))
        x = self.state
        for _ in range(self.substeps):
            x = plant_rk4_step(self.plant, self.effects, x, torque, disturbance, self._h)
        self.state = x
        self.ticks += 1

    def time_of(self, tick):
        """Return the time [s] of sample `tick` (an int or an array) as its stamp carries it."""
        return tick * self.period_ns / 1e9

    def measure(self) -> tuple[float, float, float, float]:
        """One sensor sample of the current true state (call once per sample period)."""
        return self.sensor.sample(self.state)
