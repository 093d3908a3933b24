# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The experiment on the simulated plant without ROS.

rip_sim.plant.PlantSimulator and its sensor model in a loop with the same IdentExperiment the node
runs, in the plant node's ordering (sample k measured at t_k, the command then held over (t_k,
t_k+1], and joint_states' effort at sample k+1 reporting it).

With `motor` (a DriverMotor) the driver and its card are in the loop as well: the command
becomes volts through the driver's motor model (with the measured arm speed, clipped to the
output range), and the true motor turns them into a V - b q1', which is the plant with
P6 + b driven by a V - what rip_driver.sim_daq integrates, with the true motor's constants
instead of the driver's. The recording then has the driver's effort and volts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rip_ident.experiment import ExperimentConfig, IdentExperiment
from rip_ident.recording import Recording
from rip_model.effects import PlantEffects
from rip_model.motor import MotorParams, torque_for_voltage, voltage_for_torque
from rip_model.params import PlantParams
from rip_sim.plant import PlantSimulator
from rip_sim.sensors import SensorParams

HANGING = (0.0, np.pi, 0.0, 0.0)


@dataclass(frozen=True)
class DriverMotor:
    """The rig's motor (`true`) and the driver's model of it (`model`, its parameters)."""

    true: MotorParams
    model: MotorParams
    output_range: float = 10.0   # |V| written at most [V]

    def volts(self, torque: float, arm_velocity: float) -> tuple[float, float]:
        """(volts written, torque the driver reports) for a command at the measured speed."""
        v = voltage_for_torque(self.model, torque, arm_velocity)
        if abs(v) <= self.output_range:
            return v, torque
        v = float(np.copysign(self.output_range, v))
        return v, torque_for_voltage(self.model, v, arm_velocity)


def run_experiment(plant: PlantParams, sensors: SensorParams,
                   config: ExperimentConfig | None = None, plant_dt: float = 0.001,
                   torque_limit: float = 1.0, initial_state=HANGING,
                   tail_s: float = 0.5, motor: DriverMotor | None = None,
                   effects: PlantEffects = PlantEffects()
                   ) -> tuple[Recording, IdentExperiment, np.ndarray]:
    """
    Run the whole experiment, on the plant with the rig's `effects`.

    Returns the recording, the finished experiment and the true states (n, 4) at the samples.
    `tail_s` of zero torque is recorded after the end.
    """
    if motor is not None:
        plant = plant.with_values(P6=plant.P6 + motor.true.back_emf_damping)
    sim = PlantSimulator(plant, sensors, initial_state, plant_dt, effects)
    experiment = IdentExperiment(config)
    period = sim.period
    limit = experiment.config.nominal_duration + 60.0
    rows, truth = [], []
    applied, volts = 0.0, 0.0
    tail = None
    k = 0
    while True:
        t = k * period
        truth.append(sim.state)
        measured = sim.measure()
        rows.append((t, measured[0], measured[1], applied, volts))
        u = experiment.step(t, measured)
        if experiment.done:
            tail = t if tail is None else tail
            if t - tail >= tail_s or t > limit:
                break
        applied = max(-torque_limit, min(torque_limit, u))
        if motor is None:
            sim.advance(applied)
        else:
            volts, applied = motor.volts(applied, measured[2])
            sim.advance(motor.true.torque_per_volt * volts)
        k += 1
    a = np.array(rows)
    rec = Recording(a[:, 0], a[:, 1], a[:, 2], a[:, 3], list(experiment.events), 'headless',
                    a[:, 4] if motor is not None else None)
    return rec, experiment, np.array(truth)
