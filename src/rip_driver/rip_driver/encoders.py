# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Quadrature encoder counts -> joint angles.

The rig's two encoders give 1000 pulses per revolution on each of the channels A and B; the
DAQ counters decode them X4 (every edge of A and B), i.e. 4000 counts per revolution, one
count = 2 pi / 4000 = 1.571 mrad. A counter reads 0 when its task starts, so each joint has
an initial angle: the arm reads 0 where it stands at start-up and the pendulum, which must
hang at rest when the driver starts, reads pi (q2 = 0 upright, pi hanging; see
rip_model.dynamics). `direction` is -1 when an encoder is mounted or wired so that it counts
down while its joint turns positively (REP-103: counter-clockwise seen from above for the
arm); `rip rig check` tells which one to flip.

    angle = initial_angle + direction * 2 pi counts / counts_per_rev          [rad]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rip_driver.errors import DriverParameterError
from rip_model.encoder import counts_to_angle

X4_COUNTS_PER_PULSE = 4


@dataclass(frozen=True)
class EncoderChannel:
    """One joint encoder after X4 decoding."""

    pulses_per_rev: int = 1000   # pulses per revolution on channel A (datasheet value)
    initial_angle: float = 0.0   # joint angle at the moment the counter starts  [rad]
    direction: int = 1           # +1: counts up while the joint turns positively; -1: down

    def __post_init__(self) -> None:
        if isinstance(self.pulses_per_rev, bool) or not isinstance(self.pulses_per_rev, int) \
                or self.pulses_per_rev <= 0:
            raise DriverParameterError('encoder pulses per revolution must be a positive '
                                       f'integer, got {self.pulses_per_rev!r}')
        if not math.isfinite(self.initial_angle):
            raise DriverParameterError(
                f'initial angle must be finite, got {self.initial_angle!r}')
        if self.direction not in (1, -1):
            raise DriverParameterError(
                f'encoder direction must be +1 or -1, got {self.direction!r}')

    @property
    def counts_per_rev(self) -> int:
        return X4_COUNTS_PER_PULSE * self.pulses_per_rev

    def angle(self, counts: int) -> float:
        """Joint angle [rad] for a counter reading."""
        return counts_to_angle(self.direction * counts, self.counts_per_rev, self.initial_angle)
