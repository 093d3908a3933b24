# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Tracking errors (eqs. 11-13), the filtered tracking error y (eq. 17) and condition (18).

    e1 = q_d1 - q1        arm tracking error              [rad]
    e2 = -wrap(q2)        pendulum error (q_d2 = 0)        [rad]
    y  = k1 e1 + k2 e2 + e1' + e2'                         [rad/s]

The pendulum angle arrives continuous (unwrapped); it is wrapped to (-pi, pi] here so that
upright is e2 = 0 whichever way the pendulum came up.
"""

from __future__ import annotations

import math

import numpy as np
from dataclasses import dataclass

from rip_core.jit import njit
from rip_model.params import PlantParams


@njit
def wrap_angle(angle: float) -> float:
    """Angle wrapped to (-pi, pi] [rad]."""
    wrapped = np.fmod(angle + math.pi, 2.0 * math.pi)   # C fmod, as math.fmod
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


def wrap_angles(angles) -> np.ndarray:
    """wrap_angle of every element: angles wrapped to (-pi, pi] [rad], as an array."""
    wrapped = np.fmod(np.asarray(angles, dtype=float) + math.pi, 2.0 * math.pi)
    return np.where(wrapped <= 0.0, wrapped + 2.0 * math.pi, wrapped) - math.pi


@dataclass(frozen=True)
class TrackingErrors:
    e1: float    # rad
    e2: float    # rad
    de1: float   # rad/s
    de2: float   # rad/s


def tracking_errors(state, reference) -> TrackingErrors:
    """Errors of eqs. (11)-(13) for state (q1, q2, dq1, dq2) and reference (q_d, q_d', q_d'')."""
    return TrackingErrors(*error_kernel(float(state[0]), float(state[1]), float(state[2]),
                                        float(state[3]), float(reference[0]),
                                        float(reference[1])))


@njit
def error_kernel(q1, q2, dq1, dq2, q_d, dq_d):
    """(e1, e2, e1', e2') of `tracking_errors` on plain numbers."""
    return q_d - q1, -wrap_angle(q2), dq_d - dq1, -dq2


def filtered_error(k1: float, k2: float, e: TrackingErrors) -> float:
    """Return y of eq. (17) [rad/s]."""
    return k1 * e.e1 + k2 * e.e2 + e.de1 + e.de2


@dataclass(frozen=True)
class GainCheck:
    """Outcome of condition (18); `failures` says which inequality fails and by how much."""

    satisfied: bool
    failures: tuple[str, ...]
    k2_min: float      # the lower bound on k2 for this k1 (nan when k1 is out of range)


def check_gain_condition(p: PlantParams, k1: float, k2: float) -> GainCheck:
    """
    Check condition (18) of the paper (from Aguilar-Avelar & Moreno-Valenzuela).

        P3 > P4,   0 < k1 < P5 / P7,
        k2 > (k1 P4 + P7) / P3 + k1 P5 (P3 - P4) / (P3 (P5 - k1 P7))

    Under it the zero dynamics left when y = 0 are stable (UUB).
    """
    failures = []
    if not p.P3 > p.P4:
        failures.append(f'P3 > P4 fails (P3={p.P3:g}, P4={p.P4:g})')
    k1_max = p.P5 / p.P7 if p.P7 > 0.0 else math.inf
    k2_min = math.nan
    if not 0.0 < k1 < k1_max:
        failures.append(f'0 < k1 < P5/P7 = {k1_max:.6g} fails (k1={k1:g})')
    else:
        k2_min = ((k1 * p.P4 + p.P7) / p.P3
                  + k1 * p.P5 * (p.P3 - p.P4) / (p.P3 * (p.P5 - k1 * p.P7)))
        if not k2 > k2_min:
            failures.append(f'k2 > {k2_min:.6g} fails for k1={k1:g} (k2={k2:g})')
    return GainCheck(satisfied=not failures, failures=tuple(failures), k2_min=k2_min)
