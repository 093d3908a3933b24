"""
Sensor model: quadrature encoders, noise, sampling, delay, and the velocity estimator.

The rig measures both joints with 1000-pulse quadrature encoders decoded X4 (4000 counts per
revolution) and sampled at 100 Hz; velocities are not measured but estimated from the
counts. `VelocityEstimator` is that estimator: the DAQ driver uses this very class on the
real counts, so simulation and rig differ only in where the counts come from.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from rip_sim.errors import ParameterError

TWO_PI = 2.0 * math.pi


def counts_to_angle(counts: int, counts_per_rev: int, offset: float = 0.0) -> float:
    """Convert encoder counts to angle [rad]: offset + 2 pi counts / counts_per_rev."""
    return offset + TWO_PI * counts / counts_per_rev


def angle_to_counts(angle: float, counts_per_rev: int, offset: float = 0.0) -> int:
    """Return the count of an ideal incremental encoder at `angle` [rad] (last edge passed)."""
    return math.floor((angle - offset) * counts_per_rev / TWO_PI + 1e-9)


class VelocityEstimator:
    """
    Backward difference of sampled angles, optionally through a first-order low-pass.

    v_raw[k] = (angle[k] - angle[k-1]) / T
    v[k]     = v[k-1] + alpha (v_raw[k] - v[k-1]),  alpha = T / (T + 1 / (2 pi f_c))

    cutoff_hz = 0 disables the filter (alpha = 1). Works on any number of joints at once.
    """

    def __init__(self, sample_period: float, cutoff_hz: float = 0.0, joints: int = 2) -> None:
        if not sample_period > 0.0:
            raise ParameterError(f'sample_period must be > 0 s, got {sample_period!r}')
        if not cutoff_hz >= 0.0:
            raise ParameterError(f'cutoff_hz must be >= 0 Hz, got {cutoff_hz!r}')
        self.sample_period = sample_period
        self.alpha = 1.0 if cutoff_hz == 0.0 else sample_period / (
            sample_period + 1.0 / (TWO_PI * cutoff_hz))
        self._last: list[float] | None = None
        self._velocity = [0.0] * joints

    def reset(self, angles=None) -> None:
        """Forget the history; the next update returns zero velocity unless `angles` seeds it."""
        self._last = None if angles is None else [float(a) for a in angles]
        self._velocity = [0.0] * len(self._velocity)

    def update(self, angles) -> list[float]:
        """Feed one sample of angles [rad]; returns the velocity estimates [rad/s]."""
        if self._last is None:
            self._last = [float(a) for a in angles]
            return list(self._velocity)
        inv_t = 1.0 / self.sample_period
        for i, a in enumerate(angles):
            raw = (a - self._last[i]) * inv_t
            self._velocity[i] += self.alpha * (raw - self._velocity[i])
            self._last[i] = float(a)
        return list(self._velocity)


@dataclass(frozen=True)
class SensorParams:
    """
    What the controller sees of the plant.

    counts_per_rev   encoder counts per revolution after X4 decoding; 0 = continuous angles
    angle_noise_std  standard deviation of additive Gaussian angle noise [rad]
    sample_rate      sampling frequency of the sensor and the control loop [Hz]
    velocity_from_angles  True: velocities differenced from the sampled angles (the rig);
                          False: the true velocities (plus nothing) - "ideal sensors"
    velocity_cutoff_hz    low-pass cut-off of the velocity estimator [Hz], 0 = unfiltered
    delay_samples    transport delay between sampling and availability [samples]
    seed             seed of the noise generator
    """

    counts_per_rev: int = 0
    angle_noise_std: float = 0.0
    sample_rate: float = 1000.0
    velocity_from_angles: bool = False
    velocity_cutoff_hz: float = 0.0
    delay_samples: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.counts_per_rev < 0:
            raise ParameterError(f'counts_per_rev must be >= 0, got {self.counts_per_rev}')
        if not (math.isfinite(self.angle_noise_std) and self.angle_noise_std >= 0.0):
            raise ParameterError(f'angle_noise_std must be >= 0 rad, got {self.angle_noise_std!r}')
        if not (math.isfinite(self.sample_rate) and self.sample_rate > 0.0):
            raise ParameterError(f'sample_rate must be > 0 Hz, got {self.sample_rate!r}')
        if not (math.isfinite(self.velocity_cutoff_hz) and self.velocity_cutoff_hz >= 0.0):
            raise ParameterError('velocity_cutoff_hz must be >= 0 Hz, '
                                 f'got {self.velocity_cutoff_hz!r}')
        if self.delay_samples < 0:
            raise ParameterError(f'delay_samples must be >= 0, got {self.delay_samples}')

    @property
    def sample_period(self) -> float:
        return 1.0 / self.sample_rate


class SensorModel:
    """Turns true plant states into the measurements (angles, velocities) a controller gets."""

    def __init__(self, params: SensorParams) -> None:
        self.params = params
        self._rng = np.random.default_rng(params.seed)
        self._estimator = VelocityEstimator(params.sample_period, params.velocity_cutoff_hz)
        self._queue: deque[tuple[float, float, float, float]] = deque()

    def reset(self) -> None:
        self._estimator.reset()
        self._queue.clear()

    def measure_angles(self, state) -> list[float]:
        """Sample the angles [rad] of (arm, pendulum): noise, then encoder quantization."""
        p = self.params
        angles = [float(state[0]), float(state[1])]
        if p.angle_noise_std > 0.0:
            noise = self._rng.normal(0.0, p.angle_noise_std, 2)
            angles = [angles[0] + noise[0], angles[1] + noise[1]]
        if p.counts_per_rev:
            angles = [counts_to_angle(angle_to_counts(a, p.counts_per_rev), p.counts_per_rev)
                      for a in angles]
        return angles

    def sample(self, state) -> tuple[float, float, float, float]:
        """One sample: (q1, q2, dq1, dq2) as measured, `delay_samples` samples old."""
        angles = self.measure_angles(state)
        if self.params.velocity_from_angles:
            velocities = self._estimator.update(angles)
        else:
            velocities = [float(state[2]), float(state[3])]
        measurement = (angles[0], angles[1], velocities[0], velocities[1])
        if not self.params.delay_samples:
            return measurement
        self._queue.append(measurement)
        if len(self._queue) <= self.params.delay_samples:
            return self._queue[0]
        return self._queue.popleft()
