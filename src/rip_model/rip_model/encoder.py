# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
An ideal incremental (quadrature) encoder: counts <-> angle.

The simulated sensors quantize with it (rip_sim.sensors), the simulated DAQ turns the
plant's angles into counts with it (rip_driver.sim_daq), and the driver turns the card's
counts into angles with it (rip_driver.encoders): one rule on both sides. Angles in rad,
counts since the encoder was zeroed.
"""

from __future__ import annotations

import math

from rip_core.jit import njit

TWO_PI = 2.0 * math.pi


def counts_to_angle(counts: int, counts_per_rev: int, offset: float = 0.0) -> float:
    """Convert encoder counts to angle [rad]: offset + 2 pi counts / counts_per_rev."""
    return offset + TWO_PI * counts / counts_per_rev


def angle_to_counts(angle: float, counts_per_rev: int, offset: float = 0.0) -> int:
    """
    Return the count an ideal incremental encoder shows at `angle` [rad].

    Floor: the last edge passed.
    """
    return math.floor((angle - offset) * counts_per_rev / TWO_PI + 1e-9)


@njit
def quantized(angle, counts_per_rev):
    """
    Return the angle an ideal incremental encoder with `counts_per_rev` counts reports [rad].

    That is counts_to_angle of angle_to_counts, zero offset.
    """
    return TWO_PI * math.floor(angle * counts_per_rev / TWO_PI + 1e-9) / counts_per_rev
