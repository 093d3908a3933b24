# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Sensor model: quadrature encoders, noise, sampling, delay, and the velocity estimate.

The rig measures both joints with 1000-pulse quadrature encoders decoded X4 (4000 counts per
revolution) and sampled at 100 Hz; velocities are not measured but estimated from the
counts, here with the arithmetic of rip_core.velocity (estimate_velocity), whose
VelocityEstimator the DAQ driver runs on the real counts: simulation and rig differ only in
where the counts come from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rip_core.jit import njit
from rip_core.params import param
from rip_core.velocity import estimate_velocity, velocity_filter_alpha
from rip_model.encoder import quantized
from rip_model.errors import ParameterError


@dataclass(frozen=True)
class SensorParams:
    """What the controller sees of the plant (the plant node's sensor parameters)."""

    counts_per_rev: int = param(0, 'encoder counts per revolution after X4 decoding; 0 = '
                                'continuous angles', '1', 0, 2**31 - 1, read_only=True)
    angle_noise_std: float = param(0.0, 'std of Gaussian angle noise', 'rad', 0.0, None,
                                   read_only=True)
    sample_rate: float = param(1000.0, 'sensor sampling and publishing rate', 'Hz', 1.0,
                               100000.0, read_only=True)
    velocity_from_angles: bool = param(False, 'true: velocities differenced from the sampled '
                                       'angles (the rig); false: true velocities',
                                       read_only=True)
    velocity_cutoff_hz: float = param(0.0, 'low-pass cut-off of the velocity estimate; 0 = '
                                      'unfiltered', 'Hz', 0.0, None, read_only=True)
    delay_samples: int = param(0, 'transport delay of the samples', 'samples', 0, 10000,
                               read_only=True)
    seed: int = param(0, 'seed of the angle noise (and of the random pushes)', '1', 0,
                      2**31 - 1, read_only=True)
    arm_zero_offset: float = param(0.0, 'what the arm encoder reads at the true zero (a '
                                   'mis-zeroed encoder; the controller is not told)', 'rad',
                                   -math.pi, math.pi, read_only=True)
    pendulum_zero_offset: float = param(0.0, 'what the pendulum encoder reads at the true '
                                        'upright (a mis-zeroed encoder; the controller is not '
                                        'told)', 'rad', -math.pi, math.pi, read_only=True)

    def __post_init__(self) -> None:
        if self.counts_per_rev < 0:
            raise ParameterError(f'counts_per_rev must be >= 0, got {self.counts_per_rev}')
        if not (math.isfinite(self.angle_noise_std) and self.angle_noise_std >= 0.0):
            raise ParameterError(f'angle_noise_std must be >= 0 rad, got {self.angle_noise_std!r}')
        if not (math.isfinite(self.sample_rate) and self.sample_rate > 0.0):
            raise ParameterError(f'sample_rate must be > 0 Hz, got {self.sample_rate!r}')
        if not (math.isfinite(self.velocity_cutoff_hz) and self.velocity_cutoff_hz >= 0.0):
            raise ParameterError(
                f'velocity_cutoff_hz must be >= 0 Hz, got {self.velocity_cutoff_hz!r}')
        if self.delay_samples < 0:
            raise ParameterError(f'delay_samples must be >= 0, got {self.delay_samples}')

    @property
    def sample_period(self) -> float:
        return 1.0 / self.sample_rate


# SensorModel's state as one array (`sample_kernel`): the velocity estimator's last angles
# and velocities, whether it has seen a sample, and how many samples the delay line holds.
LAST_ARM, LAST_PENDULUM, VELOCITY_ARM, VELOCITY_PENDULUM, PRIMED, QUEUED = range(6)


# The rig's sensors at a sample rate: 1000-pulse encoders decoded X4, velocities differenced
# from the counts; from RIG_FILTER_FROM_HZ on, where one count per sample is >= 0.39 rad/s,
# the difference is low-passed at RIG_VELOCITY_CUTOFF_HZ, below it is taken as it is.
RIG_COUNTS_PER_REV = 4000
RIG_FILTER_FROM_HZ = 250.0
RIG_VELOCITY_CUTOFF_HZ = 30.0


def rig_velocity_cutoff_hz(sample_rate: float) -> float:
    """Return the rig's velocity low-pass cut-off at `sample_rate` [Hz] (0: unfiltered)."""
    return RIG_VELOCITY_CUTOFF_HZ if sample_rate >= RIG_FILTER_FROM_HZ else 0.0


def rig_sensors(sample_rate: float, *, delay_samples: int = 0, angle_noise_std: float = 0.0,
                seed: int = 0) -> SensorParams:
    """Return the rig's sensors sampled at `sample_rate` [Hz] (the rules above)."""
    return SensorParams(counts_per_rev=RIG_COUNTS_PER_REV, angle_noise_std=angle_noise_std,
                        sample_rate=sample_rate, velocity_from_angles=True,
                        velocity_cutoff_hz=rig_velocity_cutoff_hz(sample_rate),
                        delay_samples=delay_samples, seed=seed)


class SensorModel:
    """Turns true plant states into the measurements (angles, velocities) a controller gets."""

    def __init__(self, params: SensorParams) -> None:
        self.params = params
        self._rng = np.random.default_rng(params.seed)
        self.alpha = velocity_filter_alpha(params.sample_period, params.velocity_cutoff_hz)
        self.state = np.zeros(6)
        self.queue = np.zeros((params.delay_samples + 1, 4))

    def reset(self) -> None:
        self.state[:] = 0.0

    def noise(self, samples: int) -> np.ndarray:
        """
        Return the next `samples` draws of angle noise, (samples, 2) [rad].

        The very numbers `samples` calls of `sample` would add.
        """
        if self.params.angle_noise_std > 0.0:
            return self._rng.normal(0.0, self.params.angle_noise_std, (samples, 2))
        return np.zeros((samples, 2))

    def measure_angles(self, state) -> list[float]:
        """Sample the angles [rad] of (arm, pendulum): noise, then encoder quantization."""
        noise = self.noise(1)[0]
        p = self.params
        return list(sampled_angles(float(state[0]), float(state[1]), noise[0], noise[1],
                                   p.counts_per_rev, p.arm_zero_offset,
                                   p.pendulum_zero_offset))

    def sample(self, state) -> tuple[float, float, float, float]:
        """One sample: (q1, q2, dq1, dq2) as measured, `delay_samples` samples old."""
        noise = self.noise(1)[0]
        p = self.params
        return sample_kernel(self.state, self.queue, float(state[0]), float(state[1]),
                             float(state[2]), float(state[3]), noise[0], noise[1],
                             p.counts_per_rev, p.velocity_from_angles, self.alpha,
                             1.0 / p.sample_period, p.arm_zero_offset,
                             p.pendulum_zero_offset)


@njit
def sampled_angles(q1, q2, noise1, noise2, counts_per_rev, arm_offset, pendulum_offset):
    """
    Return the (arm, pendulum) angles as sampled [rad].

    The encoders' zero offsets and the noise added, then quantized (0 counts: continuous).
    """
    arm, pendulum = q1 + noise1, q2 + noise2
    if arm_offset != 0.0:       # an offset of 0 adds nothing, not even a -0.0 made +0.0
        arm += arm_offset
    if pendulum_offset != 0.0:
        pendulum += pendulum_offset
    if counts_per_rev:
        return quantized(arm, counts_per_rev), quantized(pendulum, counts_per_rev)
    return arm, pendulum


@njit
def sample_kernel(sensor, queue, q1, q2, dq1, dq2, noise1, noise2, counts_per_rev,
                  velocity_from_angles, alpha, inverse_period, arm_offset, pendulum_offset):
    """
    SensorModel.sample on its state arrays.

    `sensor`: see the indices above; `queue`: the delay line, delay_samples + 1 rows. Noise,
    then encoder quantization, then velocities from the angles (or the true ones), then the
    delay.
    """
    arm, pendulum = sampled_angles(q1, q2, noise1, noise2, counts_per_rev, arm_offset,
                                   pendulum_offset)
    if not velocity_from_angles:
        v1, v2 = dq1, dq2
    elif sensor[PRIMED] == 0.0:
        sensor[LAST_ARM], sensor[LAST_PENDULUM], sensor[PRIMED] = arm, pendulum, 1.0
        v1, v2 = sensor[VELOCITY_ARM], sensor[VELOCITY_PENDULUM]
    else:
        v1 = estimate_velocity(sensor, sensor[2:4], 0, arm, alpha, inverse_period)
        v2 = estimate_velocity(sensor, sensor[2:4], 1, pendulum, alpha, inverse_period)
        sensor[VELOCITY_ARM], sensor[VELOCITY_PENDULUM] = v1, v2
    delay = queue.shape[0] - 1
    if delay == 0:
        return arm, pendulum, v1, v2
    queued = int(sensor[QUEUED])
    row = queue[queued]
    row[0], row[1], row[2], row[3] = arm, pendulum, v1, v2
    queued += 1
    out = queue[0]
    result = (out[0], out[1], out[2], out[3])
    if queued > delay:
        for i in range(queued - 1):
            queue[i, :] = queue[i + 1, :]
        queued -= 1
    sensor[QUEUED] = queued
    return result
