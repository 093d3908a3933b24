# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""What the fit reads from a recording: sample times, measured angles, applied torque, phases."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Recording:
    """
    One experiment; arrays of equal length n, in sample order.

    t       sample times [s] (from the joint_states stamps)
    q1, q2  measured arm and pendulum angles [rad] (pendulum continuous, pi hanging)
    effort  arm torque applied over the period that ended at each sample [N m]
    phases  (name, start time [s]) of the experiment's phases, in order; empty when unknown
    source  where it came from (bag path), for messages and the output file's comment
    volts   the rig's DAQ output voltage, the mean over the same periods as effort [V] (the
            driver's driver/voltage), NaN where it was not recorded; None without a driver
    """

    t: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    effort: np.ndarray
    phases: list[tuple[str, float]] = field(default_factory=list)
    source: str = ''
    volts: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t)

    def phase_mask(self, names) -> np.ndarray:
        """Return the samples that lie in one of the named phases (by each phase's start time)."""
        mask = np.zeros(len(self.t), dtype=bool)
        starts = [s for _, s in self.phases] + [np.inf]
        for (name, start), end in zip(self.phases, starts[1:]):
            if name in names:
                mask |= (self.t >= start) & (self.t < end)
        return mask

    def has_phase(self, name: str) -> bool:
        return any(n == name for n, _ in self.phases)
