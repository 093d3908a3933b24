# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The velocity estimate of sampled angles: a backward difference, optionally low-passed.

Shared by the simulated sensor model (rip_sim.sensors, whose compiled kernel calls
`estimate_velocity`) and the rig driver (rip_driver), so both estimate velocities with the
same arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from rip_core.errors import GuardParameterError
from rip_core.jit import njit

TWO_PI = 2.0 * math.pi


class VelocityEstimator:
    """
    Backward difference of sampled angles, optionally through a first-order low-pass.

    v_raw[k] = (angle[k] - angle[k-1]) / T
    v[k]     = v[k-1] + alpha (v_raw[k] - v[k-1]),  alpha = T / (T + 1 / (2 pi f_c))

    cutoff_hz = 0 disables the filter (alpha = 1). Works on any number of joints at once.
    The arithmetic is `estimate_velocity`, the sensor kernel's own.
    """

    def __init__(self, sample_period: float, cutoff_hz: float = 0.0, joints: int = 2) -> None:
        if not sample_period > 0.0:
            raise GuardParameterError(f'sample_period must be > 0 s, got {sample_period!r}')
        if not cutoff_hz >= 0.0:
            raise GuardParameterError(f'cutoff_hz must be >= 0 Hz, got {cutoff_hz!r}')
        self.sample_period = sample_period
        self.alpha = velocity_filter_alpha(sample_period, cutoff_hz)
        self._last = np.zeros(joints)
        self._velocity = np.zeros(joints)
        self._primed = False

    def reset(self, angles=None) -> None:
        """Forget the history; the next update returns zero velocity unless `angles` seeds it."""
        self._velocity[:] = 0.0
        self._primed = angles is not None
        if self._primed:
            self._last[:] = [float(a) for a in angles]

    def update(self, angles) -> list[float]:
        """Feed one sample of angles [rad]; returns the velocity estimates [rad/s]."""
        if not self._primed:
            self._last[:] = [float(a) for a in angles]
            self._primed = True
            return self._velocity.tolist()
        for i, a in enumerate(angles):
            self._velocity[i] = estimate_velocity(self._last, self._velocity, i, float(a),
                                                  self.alpha, 1.0 / self.sample_period)
        return self._velocity.tolist()


def velocity_filter_alpha(sample_period: float, cutoff_hz: float) -> float:
    """Return alpha of VelocityEstimator [1]: 1 without a filter (cutoff_hz = 0)."""
    return 1.0 if cutoff_hz == 0.0 else sample_period / (sample_period
                                                         + 1.0 / (TWO_PI * cutoff_hz))


@njit
def estimate_velocity(last, velocity, joint, angle, alpha, inverse_period):
    """One VelocityEstimator step of `joint`: updates last[joint], returns v[k] [rad/s]."""
    raw = (angle - last[joint]) * inverse_period
    last[joint] = angle
    return velocity[joint] + alpha * (raw - velocity[joint])
