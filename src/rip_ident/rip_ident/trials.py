"""Seeded identification trials on the simulated plant (the floors' test and benchmark).

A trial: P_i scaled by factors drawn from U[0.7, 1.3] (redrawn while the plant is invalid),
the rig's sensors (4000 counts/rev, Gaussian angle noise, velocities differenced from the
counts), the headless experiment, the fit; it reports the relative errors, whether each true
P lies inside its interval, and the twin's validation errors.
"""

from __future__ import annotations

import numpy as np

from rip_ident.fit import identify
from rip_ident.headless import run_experiment
from rip_sim.regressor import NAMES
from rip_sim.errors import ParameterError
from rip_sim.params import PlantParams
from rip_sim.sensors import SensorParams

SCALE = (0.7, 1.3)


def perturbed_plant(seed: int, nominal: PlantParams | None = None) -> PlantParams:
    rng = np.random.default_rng(seed)
    nominal = nominal or PlantParams()
    while True:
        try:
            return PlantParams(**{k: v * rng.uniform(*SCALE) for k, v in nominal.as_dict().items()})
        except ParameterError:
            continue


def rig_sensors(sample_rate: float, seed: int, angle_noise_std: float = 0.001) -> SensorParams:
    return SensorParams(counts_per_rev=4000, angle_noise_std=angle_noise_std,
                        sample_rate=sample_rate, velocity_from_angles=True,
                        velocity_cutoff_hz=min(30.0, 0.3 * sample_rate), seed=seed)


def run_trial(seed: int, sample_rate: float, angle_noise_std: float = 0.001) -> dict:
    true = perturbed_plant(seed)
    rec, experiment, _ = run_experiment(true, rig_sensors(sample_rate, seed, angle_noise_std))
    result = identify([rec])
    truth = true.as_dict()
    return {'seed': seed, 'sample_rate': sample_rate, 'aborted': experiment.aborted,
            'duration_s': float(rec.t[-1]),
            'rel_error': {n: (result.P[n] - truth[n]) / truth[n] for n in NAMES},
            'inside': {n: abs(result.P[n] - truth[n]) <= result.ci[n] for n in NAMES},
            'validation_rms_rad': result.validation_rms, 'true': truth, 'P': result.P,
            'ci': result.ci}
