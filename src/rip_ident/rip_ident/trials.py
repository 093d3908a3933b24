# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Seeded identification trials on the simulated plant (the floors' test and benchmark).

A trial: P_i scaled by factors drawn from U[0.7, 1.3] (redrawn while the plant is invalid),
the rig's sensors (4000 counts/rev, Gaussian angle noise, velocities differenced from the
counts), the headless experiment, the fit; it reports the relative errors, whether each true
P lies inside its interval, and the twin's validation errors. With `effects` the plant has the
rig's dry friction and dead-zone and its pendulum encoder reads `pendulum_zero_offset` off;
the trial then reports the identified effects beside the true ones.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rip_ident.fit import identify
from rip_ident.headless import DriverMotor, run_experiment
from rip_ident.motor import identify_with_motor
from rip_model.effects import PlantEffects
from rip_model.errors import ParameterError
from rip_model.motor import MotorParams
from rip_model.params import PlantParams
from rip_model.regressor import NAMES
from rip_sim.sensors import RIG_VELOCITY_CUTOFF_HZ, SensorParams, rig_sensors

SCALE = (0.7, 1.3)
MOTOR_SCALE = (0.8, 1.2)
MOTOR_DRAWN = ('torque_constant', 'back_emf_constant', 'armature_resistance', 'amplifier_gain')


def perturbed_plant(seed: int, nominal: PlantParams | None = None) -> PlantParams:
    rng = np.random.default_rng(seed)
    nominal = nominal or PlantParams()
    while True:
        try:
            return PlantParams(**{k: v * rng.uniform(*SCALE)
                                  for k, v in nominal.as_dict().items()})
        except ParameterError:
            continue


TRIAL_NOISE_STD = 0.001   # angle noise of a trial's encoders beside their counts [rad]


def experiment_velocity_cutoff_hz(sample_rate: float) -> float:
    """
    Return the velocity low-pass of an identification experiment at `sample_rate` [Hz].

    The experiment filters at every rate (30 Hz, at most 0.3 of the rate), where the rig's
    rule for balance leaves velocities unfiltered below 250 Hz (rip_sim.sensors): there the
    filter's lag costs a balance loop more than it gains, while the fit of P2 at 100 Hz is
    better with it (benchmarks/ident.py).
    """
    return min(RIG_VELOCITY_CUTOFF_HZ, 0.3 * sample_rate)


def trial_sensors(sample_rate: float, seed: int,
                  angle_noise_std: float = TRIAL_NOISE_STD) -> SensorParams:
    """Return a trial's sensors: the rig's, with noise and the experiment's low-pass."""
    return replace(rig_sensors(sample_rate, angle_noise_std=angle_noise_std, seed=seed),
                   velocity_cutoff_hz=experiment_velocity_cutoff_hz(sample_rate))


def run_trial(seed: int, sample_rate: float, angle_noise_std: float = 0.001,
              effects: PlantEffects = PlantEffects(), pendulum_zero_offset: float = 0.0) -> dict:
    true = perturbed_plant(seed)
    sensors = replace(trial_sensors(sample_rate, seed, angle_noise_std),
                      pendulum_zero_offset=pendulum_zero_offset)
    rec, experiment, _ = run_experiment(true, sensors, effects=effects)
    result = identify([rec])
    truth = true.as_dict()
    true_effects = {'coulomb_arm': effects.coulomb_arm,
                    'coulomb_pendulum': effects.coulomb_pendulum,
                    'pendulum_zero_offset': pendulum_zero_offset, 'deadzone': effects.deadzone}
    return {'seed': seed, 'sample_rate': sample_rate, 'aborted': experiment.aborted,
            'effects': result.effects, 'true_effects': true_effects,
            'duration_s': float(rec.t[-1]),
            'rel_error': {n: (result.P[n] - truth[n]) / truth[n] for n in NAMES},
            'inside': {n: abs(result.P[n] - truth[n]) <= result.ci[n] for n in NAMES},
            'validation_rms_rad': result.validation_rms, 'true': truth, 'P': result.P,
            'ci': result.ci}


def perturbed_motor(seed: int, nominal: MotorParams | None = None) -> MotorParams:
    rng = np.random.default_rng([seed, 1])
    nominal = nominal or MotorParams()
    return MotorParams(**{**vars(nominal), **{n: getattr(nominal, n) * rng.uniform(*MOTOR_SCALE)
                                              for n in MOTOR_DRAWN}})


def run_motor_trial(seed: int, sample_rate: float, angle_noise_std: float = 0.001) -> dict:
    true, motor, driver = perturbed_plant(seed), perturbed_motor(seed), MotorParams()
    rec, experiment, _ = run_experiment(true, trial_sensors(sample_rate, seed, angle_noise_std),
                                        motor=DriverMotor(motor, driver))
    truth = true.as_dict()
    fits = {'effort': identify([rec]), 'volts, true datasheet': identify_with_motor([rec], motor),
            'volts, default datasheet': identify_with_motor([rec], driver)}
    rel = {k: {n: (r.P[n] - truth[n]) / truth[n] for n in NAMES} for k, r in fits.items()}
    inside = {k: {n: abs(r.P[n] - truth[n]) <= r.ci[n] for n in NAMES} for k, r in fits.items()}
    # What the volts determine whatever the datasheet: P / a and (P6 + b) / a.
    a, damping = motor.torque_per_volt, truth['P6'] + motor.back_emf_damping
    default = fits['volts, default datasheet']
    ratios = {n: default.P[n] / driver.torque_per_volt / (truth[n] / a) - 1.0
              for n in NAMES if n != 'P6'}
    ratios['P6+b'] = default.motor.total_damping / driver.torque_per_volt / (damping / a) - 1.0
    return {'seed': seed, 'sample_rate': sample_rate, 'aborted': experiment.aborted,
            'motor': vars(motor), 'rel_error': rel, 'inside': inside, 'ratio_error': ratios,
            'validation_rms_rad': {k: r.validation_rms for k, r in fits.items()}}
