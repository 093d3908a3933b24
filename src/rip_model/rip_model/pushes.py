# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Seeded random pushes on the pendulum: torque pulses at the times of a Poisson process.

A push is a torque of +-push_torque [N m] (either sign, equally likely) on the pendulum joint
for push_duration [s]; pushes start at the arrivals of a Poisson process of push_rate [1/s]
(exponential gaps, mean 1 / push_rate), and two that overlap add. The draw is the seed's
own stream (numpy's SeedSequence of (seed, PUSH_STREAM)), so the same seed gives the same
pushes whatever else draws from it (the sensor noise), in every process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rip_core.params import param
from rip_model.errors import ParameterError

PUSH_STREAM = 0x9055   # the pushes' stream of a seed (module doc)


@dataclass(frozen=True)
class PushParams:
    """Random pushes on the pendulum (module doc); push_rate 0: none."""

    push_rate: float = param(0.0, 'mean number of random pushes on the pendulum per second',
                             '1/s', 0.0, read_only=True)
    push_torque: float = param(0.05, 'torque of a random push on the pendulum (either sign)',
                               'N m', 0.0, read_only=True)
    push_duration: float = param(0.1, 'duration of a random push', 's', 0.0, read_only=True)

    def __post_init__(self) -> None:
        for name in ('push_rate', 'push_torque', 'push_duration'):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise ParameterError(f'{name} must be a finite number >= 0, got {value!r}')


class PushTrain:
    """The pushes of `params` drawn from `seed`, as far ahead as asked (module doc)."""

    def __init__(self, params: PushParams, seed: int) -> None:
        self.params = params
        self._rng = np.random.default_rng(np.random.SeedSequence([int(seed), PUSH_STREAM]))
        self._pushes: list[tuple[float, float]] = []   # (start [s], torque [N m])
        self._next = 0.0                                # start of the next push not drawn
        self._on = params.push_rate > 0.0 and params.push_torque > 0.0 \
            and params.push_duration > 0.0
        self._first_active = 0                          # pushes before it have ended

    def _draw_until(self, t: float) -> None:
        while self._on and self._next <= t:
            self._next += float(self._rng.exponential(1.0 / self.params.push_rate))
            sign = 1.0 if self._rng.random() < 0.5 else -1.0
            self._pushes.append((self._next, sign * self.params.push_torque))

    def schedule(self, horizon: float) -> list[tuple[float, float]]:
        """[(start [s], torque [N m])] of the pushes that start before `horizon` [s]."""
        self._draw_until(horizon)
        return [(start, torque) for start, torque in self._pushes if start < horizon]

    def torque_at(self, t: float) -> float:
        """Return the pushes' torque on the pendulum at `t` [s] (times asked in order)."""
        self._draw_until(t)
        duration, total = self.params.push_duration, 0.0
        while (self._first_active < len(self._pushes)
               and self._pushes[self._first_active][0] + duration <= t):
            self._first_active += 1
        for start, torque in self._pushes[self._first_active:]:
            if start <= t < start + duration:
                total += torque
        return total
