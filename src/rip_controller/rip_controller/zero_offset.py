# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Online estimate of the pendulum encoder's zero offset while the pendulum balances.

The offset delta [rad] is what the pendulum encoder reads with the pendulum truly upright:
q2_measured = q2 + delta. Every law takes q2 = 0 for upright, so an uncorrected delta moves
the equilibrium of y = k1 e1 + k2 e2 + e1' + e2' (e2 = -delta with the pendulum truly
upright) to e1 = (k2 / k1) delta: the arm stands off its reference by five times the offset
with the default gains, and the LQR's by K_q2 / K_q1 delta.

Why the pendulum's mean angle gives it away: a balanced pendulum at rest stands truly
upright, whatever the arm does on average. The pendulum row of eq. (1) near upright is

    P5 q2 = P3 q1'' + P4 q2'' + P7 q2' - d            (d: pushes and dry friction)

so with a low-pass L(s) = 1 / (tau s + 1) applied to both sides and q2 = q2_measured - delta,

    delta = L[q2_m] - (P3 L[q1''] + P4 L[q2''] + P7 L[q2']) / P5

where L[x'] = (x - L[x]) / tau needs no differentiation: L[q1''] = (q1' - L[q1']) / tau,
L[q2''] = (q2' - L[q2']) / tau, L[q2'] = (q2_m - L[q2_m]) / tau. That raw value (`raw`)
is filtered once more with the same tau into the estimate. The low-pass rejects the
balance loop's own oscillation; the model terms remove what a tracked reference's
accelerations do to the mean angle (P3 / P5 q1'' is 4 mrad at the default sine's 0.125
rad/s^2); d averages out where pushes and friction have no preferred direction.

Runs only while the controller balances (BALANCE); the filters start again at each catch
and the estimate moves only after WARM_UP time constants (until then the filters still
carry the catch's transient). The estimate is kept across falls (it is the encoder's, not
the episode's), clipped to +-limit, and starts from the configured pendulum_offset; with
tau = 0 it stays where it is.

Units: angles rad, velocities rad/s, tau s, P as rip_model.params.
"""

from __future__ import annotations

import numpy as np

from rip_core.jit import njit

WARM_UP = 3.0   # time constants of filtering before the estimate moves

# the state array: the estimate [rad], L[q2_m] [rad], L[q1'] and L[q2'] [rad/s], the time
# the filters have run [s] (0: start them at the next update)
ESTIMATE, MEAN_ANGLE, MEAN_ARM_VELOCITY, MEAN_PENDULUM_VELOCITY, RUN_TIME = range(5)


def zero_offset_state(initial: float) -> np.ndarray:
    """Return the estimator's state array, the estimate at `initial` [rad]."""
    state = np.zeros(5)
    state[ESTIMATE] = initial
    return state


@njit
def zero_offset_update(state, tau, limit, P3, P4, P5, P7, q2_m, dq1, dq2, period):
    """
    One balanced step of the estimator (module docstring); returns the raw value [rad].

    q2_m is the measured pendulum angle wrapped to (-pi, pi] [rad]; tau <= 0 leaves the
    estimate where it is. The filters are discrete at the control period [s], one step per
    call: a late sample shifts them by a step, no more.
    """
    if not tau > 0.0:
        return state[ESTIMATE]
    if state[RUN_TIME] == 0.0:
        state[MEAN_ANGLE], state[MEAN_ARM_VELOCITY], state[MEAN_PENDULUM_VELOCITY] = (
            q2_m, dq1, dq2)
    a = min(1.0, period / tau)
    state[MEAN_ANGLE] += a * (q2_m - state[MEAN_ANGLE])
    state[MEAN_ARM_VELOCITY] += a * (dq1 - state[MEAN_ARM_VELOCITY])
    state[MEAN_PENDULUM_VELOCITY] += a * (dq2 - state[MEAN_PENDULUM_VELOCITY])
    state[RUN_TIME] += period
    raw = state[MEAN_ANGLE] - (P3 * (dq1 - state[MEAN_ARM_VELOCITY])
                               + P4 * (dq2 - state[MEAN_PENDULUM_VELOCITY])
                               + P7 * (q2_m - state[MEAN_ANGLE])) / (P5 * tau)
    if state[RUN_TIME] > WARM_UP * tau:
        estimate = state[ESTIMATE] + a * (raw - state[ESTIMATE])
        state[ESTIMATE] = max(-limit, min(limit, estimate))
    return raw


@njit
def zero_offset_pause(state):
    """Stop the filters (outside BALANCE); the estimate is kept."""
    state[RUN_TIME] = 0.0


def zero_offset_reset(state: np.ndarray, initial: float) -> None:
    """Start again from `initial` [rad] (the controller's reset)."""
    state[:] = zero_offset_state(initial)
