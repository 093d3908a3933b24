# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Discrete LQR around upright, designed for the sampled loop (the catch and `law: lqr`).

The nominal model is linearised at upright rest, x = (q1, q2, q1', q2') = 0, u = 0
(rip_model.dynamics.linearize), and discretised for a zero-order hold of one control period
T:  x[k+1] = A_d x[k] + B_d u[k],  A_d = e^{A T},  B_d = int_0^T e^{A s} ds B.
The gain K of u = -K (x - x_ref) minimises sum x' Q x + R u^2 over that discrete model,
from the discrete algebraic Riccati equation (solved by doubling). A transport
delay is not part of this model: the controller's one-step state predictor
(rip_controller.predictor) hands the law the state at the time its command acts.

Q = diag(lqr_q_arm, lqr_q_pendulum, lqr_q_arm_velocity, lqr_q_pendulum_velocity)
[1/rad^2, 1/rad^2, s^2/rad^2, s^2/rad^2], R = lqr_r [1/(N m)^2]. The cost-to-go x' P x
sums over samples; times T it is the cost per second of a continuous loop, a number that
does not change with the rate [s]: `value`, the measure of how far a state is from home.
`value` leaves the arm position out by default: where the arm stands does not decide
whether the pendulum is caught or settled.

Tracking: x_ref = (q_d, 0, q_d', 0), plus the feed-forward torque that gives the arm the
acceleration q_d'' on the linear model with the pendulum upright.

The catch test (`holds`): x' P x alone says nothing about the torque limit. Whether the
saturated, sampled LQR brings a state home is decided by a rollout: the nominal nonlinear
model (RK4), the LQR sampled and held at the control period and clipped to +-u_max, from
that state for a horizon; the state counts as caught when |q2| stayed below the fall angle
and the cost-to-go at the end is below the hand-over level. Compiled (rip_core.jit), so that a
rollout fits in a control step.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import math

import numpy as np

from rip_controller.errors import GainError
from rip_core import linalg
from rip_core.jit import njit
from rip_model.dynamics import linearize, rk4_kernel
from rip_model.params import PlantParams

UPRIGHT = (0.0, 0.0, 0.0, 0.0)
MAX_ROLLOUT_STEP = 0.002   # s, RK4 step of the catch rollout
RICCATI_TOLERANCE = 1e-10
RICCATI_MAX_ITERATIONS = 200


def expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring a 20-term Taylor series (small matrices)."""
    norm = float(np.max(np.sum(np.abs(m), axis=1)))
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0.5 else 0
    a = m / (2.0 ** squarings)
    term = np.eye(len(m))
    out = term.copy()
    for i in range(1, 21):
        term = linalg.matmul(term, a) / i
        out = out + term
    for _ in range(squarings):
        out = linalg.matmul(out, out)
    return out


def discretize(a: np.ndarray, b: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold (A_d, B_d) of x' = A x + B u for sample period `period` [s]."""
    n, m = a.shape[0], b.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a
    block[:n, n:] = b
    e = expm(block * period)
    return e[:n, :n], e[:n, n:]


def solve_dare(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """
    Return P of the discrete algebraic Riccati equation.

    P = Q + A' P A - A' P B (R + B' P B)^-1 B' P A, by the structure-preserving doubling
    algorithm (quadratic convergence: a few dozen iterations even for poles near 1):
        W = I + G_k H_k,  A_k+1 = A_k W^-1 A_k,  G_k+1 = G_k + A_k W^-1 G_k A_k',
        H_k+1 = H_k + A_k' H_k W^-1 A_k,   from A_0 = A, G_0 = B R^-1 B', H_0 = Q;  H_k -> P.
    """
    n = len(a)
    a_k, g_k, h_k = a.copy(), linalg.matmul(b, linalg.solve(r, b.T)), q.copy()
    for _ in range(RICCATI_MAX_ITERATIONS):
        w = np.eye(n) + linalg.matmul(g_k, h_k)
        w_a = linalg.solve(w, a_k)
        w_g = linalg.solve(w, g_k)
        h_next = h_k + linalg.matmul(linalg.matmul(a_k.T, h_k), w_a)
        g_k = g_k + linalg.matmul(linalg.matmul(a_k, w_g), a_k.T)
        a_k = linalg.matmul(a_k, w_a)
        h_next = 0.5 * (h_next + h_next.T)
        if np.max(np.abs(h_next - h_k)) <= RICCATI_TOLERANCE * max(1.0, np.max(np.abs(h_next))):
            return h_next
        h_k = h_next
    raise GainError('the LQR Riccati iteration did not converge: check lqr_q_* and lqr_r')


@dataclass(frozen=True)
class LqrDesign:
    gain: np.ndarray          # K, 1 x 4: u = -K (x - x_ref)   [N m per rad, N m s per rad]
    cost: np.ndarray          # P, 4 x 4: cost-to-go x' P x
    arm_feedforward: float    # N m per rad/s^2 of arm acceleration (linear model, upright)
    closed_loop_poles: np.ndarray  # eigenvalues of A_d - B_d K (inside the unit circle)
    period: float             # s

    def value(self, error, arm_position: bool = False) -> float:
        """
        Return T x' P x [s] of a state error (q1 - q_d, q2, q1' - q_d', q2').

        By default the arm position error is left out.
        """
        arm = float(error[0]) if arm_position else 0.0
        return float(cost_to_go(self.cost, self.period, arm, float(error[1]), float(error[2]),
                                float(error[3])))


@lru_cache(maxsize=64)
def design(model: PlantParams, period: float, weights: tuple[float, float, float, float],
           r: float) -> LqrDesign:
    """
    Return the discrete LQR of this module for `model` at sample period `period` [s].

    Cached: the controllers of a sweep share it; its arrays are read-only.
    """
    a, b = linearize(model, UPRIGHT)
    a_d, b_d = discretize(a, b, period)
    q = np.diag(weights)
    p = solve_dare(a_d, b_d, q, np.array([[r]]))
    bp = linalg.matmul(b_d.T, p)
    k = linalg.solve(np.array([[r]]) + linalg.matmul(bp, b_d), linalg.matmul(bp, a_d))
    poles = np.linalg.eigvals(a_d - linalg.matmul(b_d, k))  # reported only: LAPACK's
    # arm acceleration per unit torque at upright rest: q1'' = B[2] u (linear model)
    out = LqrDesign(k.reshape(4).copy(), p, 1.0 / float(b[2, 0]), poles, period)
    for array in (out.gain, out.cost, out.closed_loop_poles):
        array.flags.writeable = False
    return out


@njit(inline=True)
def arm_stop(q1, dq1, brake_accel):
    """
    Return where the arm comes to rest [rad] under a constant deceleration.

    From q1 [rad] moving at dq1 [rad/s], decelerated at brake_accel [rad/s^2]:
    q1 + dq1 |dq1| / (2 brake_accel). The supervisor's arm-limit rule and the catch test's
    rollout both use it.
    """
    return q1 + dq1 * abs(dq1) / (2.0 * brake_accel)


@njit
def rollout_cost(P1, P2, P3, P4, P5, P6, P7, gain, cost, q1_error_max, u_max, period,
                 steps, fall_angle, arm_offset, arm_reach, brake_accel, q1, q2, w1, w2):
    """
    Return T x' P x after `steps` periods of the saturated LQR on the nominal model.

    The rollout starts from (q1 - q_d, q2, q1' - q_d', q2') with a still reference; the arm
    position is left out of the cost. Inf when |q2| passed fall_angle on the way, or when
    the arm could not stop within `arm_reach` [rad] (`arm_stop` from the arm angle, the error
    plus `arm_offset`, the reference at the start), brake_accel [rad/s^2] the arm's
    deceleration under the brake.
    """
    substeps = max(1, int(math.ceil(period / MAX_ROLLOUT_STEP - 1e-9)))
    h = period / substeps
    for _ in range(steps):
        e1 = max(-q1_error_max, min(q1_error_max, q1))
        u = -(gain[0] * e1 + gain[1] * q2 + gain[2] * w1 + gain[3] * w2)
        u = max(-u_max, min(u_max, u))
        for _ in range(substeps):
            q1, q2, w1, w2 = rk4_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, 0.0, h)
        stop = arm_stop(q1 + arm_offset, w1, brake_accel)
        if abs(q2) > fall_angle or abs(stop) > arm_reach or not math.isfinite(q2):
            return math.inf
    return cost_to_go(cost, period, 0.0, q2, w1, w2)


@njit
def cost_to_go(cost, period, q1, q2, w1, w2):
    """T x' P x [s] of x = (q1, q2, w1, w2); compiled: the supervisor asks it every step."""
    x = (q1, q2, w1, w2)
    total = 0.0
    for i in range(4):
        for j in range(4):
            total += x[i] * cost[i, j] * x[j]
    return total * period
