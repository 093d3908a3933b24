# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Online estimate of the plant's P1..P7 and the arm's Coulomb friction from angles and torques.

The estimate uses the angles the controller receives and the motor torques it commands
(the law's plus the friction the command makes up for; the dead-zone's inverse left out):
the swing-up and the catch test work with the plant as it is, not as the nominal model says.

Why: a Furuta pendulum's swing-up and catch depend on its model far more than the balance
law does. With the arm-pendulum coupling strong (P3^2 close to P1 P4, so M is nearly
singular at hanging), the arm answers a torque several times faster than the nominal model
predicts; the swing-up, which realises an arm acceleration through the model, then drives
the arm far harder than it asks, the arm's speed throws the pendulum back from the
horizontal (the centrifugal term P2 sin q2 cos q2 q1'^2 of eq. 1) and the pumping stalls.
With the coupling weak, the nominal model overstates how hard the arm can brake the
pendulum, and a catch test on it accepts a pendulum that will fall. Both need the plant's
own P, and the swing-up itself excites every one of them.

Equations: eq. (1) is linear in P (rip_model.regressor), Y(q, q', q'') P = [u, 0]. The
derivatives come from the measured angles by central differences over +-H (H =
STENCIL_S, rounded to whole periods h = H / T), centred on sample m - h:
    q'  = (q[m] - q[m - 2h]) / (2H),   q'' = (q[m] - 2 q[m - h] + q[m - 2h]) / H^2.
The second difference is the acceleration averaged with the triangle (H - |s|) / H^2 over
+-H, so the torque on the right-hand side is the torques of the 2h periods in between
averaged with the same triangle (`triangle_weights`; exact for a piecewise-constant
acceleration), and Y is evaluated at the centre. A 2 x 8 block every ROW_SPACING_S
(every sample at 100 Hz, every tenth at 1 kHz: rows closer than that repeat each other); with
4000-count encoders the quantisation noise of q'' is about 0.7 rad/s^2 at H = 40 ms,
whatever the control rate. H trades that noise against the stencil's own error (the terms
of Y besides q'' are taken at the centre, not averaged, an error of order (w H)^2 / 12 for
a swing at w): noise in the accelerations shrinks a least-squares estimate (errors in the
variables), and at H = 20 ms P1, P3, P4 and P5 came out 12 to 18 % low on the nominal
plant at 1 kHz, at H = 40 ms within 3 % (P2, weakly excited by a swing-up, within 20 %).

Timing: the angles received at step k were measured delay_samples (d) periods earlier; the
command sent at step j acts over [j T, (j + 1) T] (zero-order hold). The 2h torques between
the outer angles of a row are therefore the commands sent at steps k - d - 2h .. k - d - 1.
A step whose dt is not one period (a late sample, a stall) breaks the stencil: the history
is dropped and rows start again (`gap`). A step where the torque applied is not the one sent
(the supervisor's actuator check), or one whose stencil spans such a step, adds no row.

Estimate: ridge regression towards the nominal model,
    P_hat = argmin  sum_rows |Y P - tau|^2 / sigma_r^2 + sum_i ((P_i - P0_i) / (prior P0_i))^2
with sigma_r = RESIDUAL_STD [N m] the assumed residual per row and `prior` the relative
standard deviation of the nominal values (online_model_prior): with no data, P_hat = P0;
with a few hundred rows of swing-up the data decide.

The arm's dry friction c [N m] is an eighth unknown: the arm row reads
u = Y_1 P + c tanh(q1' / v_s) (v_s = friction_velocity, the shape the compensation makes up
for, rip_controller.compensation), u the motor's torque (the law's plus the friction made up
for: the estimate is of the whole friction, not of what is left of it). Its prior is 0 with
std FRICTION_PRIOR_STD; a swing-up's reversals of the arm tell c from the viscous P6 (c does
not grow with the speed). Solved every SOLVE_EVERY rows (an 8 x 8 system, every 50 ms); c
stays within [0, FRICTION_MAX]. The estimate is clipped into [P0 / BOUND, BOUND P0] entry by entry,
and P3 is lowered where needed to keep M positive definite at every angle, P1 P4 >= P3^2
(1 + SINGULAR_MARGIN) (a plant near that edge has an arm that a torque moves almost
without inertia at hanging; the estimate must be able to get close to it).
"""

from __future__ import annotations

import math

import numpy as np

from rip_core.jit import njit
from rip_model.params import PlantParams
from rip_model.regressor import regressor_into

STENCIL_S = 0.04         # H, half-width of the difference stencil [s]
FRICTION = 7             # index of the arm's Coulomb friction c [N m] in the estimate
FRICTION_PRIOR_STD = 0.05  # N m, the prior's std of c (its mean: 0)
FRICTION_MAX = 0.3       # N m, c stays within [0, this]
RESIDUAL_STD = 0.2       # sigma_r, assumed residual of one row [N m]
ROW_SPACING_S = 0.01     # a row every this many seconds (rows closer are nearly the same)
SOLVE_EVERY = 5          # rows between two solves
BOUND = 3.0              # estimates stay within [P0 / BOUND, BOUND P0]
SINGULAR_MARGIN = 0.01   # P1 P4 must exceed P3^2 by this fraction


def triangle_weights(h: int) -> np.ndarray:
    """
    Weights of the 2h period torques in a second difference over +-h periods.

    The integral of the triangle (h - |s|) / h^2 over each period [1]; they sum to 1.
    """
    def primitive(s: float) -> float:
        return (h * s - 0.5 * s * abs(s)) / h ** 2
    edges = np.arange(-h, h + 1, dtype=float)
    return np.array([primitive(b) - primitive(a) for a, b in zip(edges[:-1], edges[1:])])


# OnlineModel's counters as one array (the kernels below)
APPLIED_RUN, STEPS, ANGLES, SENT, PENDING, ROWS = range(6)


class OnlineModel:
    """
    Online estimate of P1..P7 and c; `estimate` is the current P_hat (c: p_hat[FRICTION]).

    Call `observe` with each step's received angles, then `record` with the motor torque (and
    whether it is the torque applied).

    The state is a handful of arrays (`arrays`, in the order the kernels take them) so
    that the compiled controller step works on the very same numbers.
    """

    def __init__(self, nominal: PlantParams, period: float, delay_samples: int,
                 prior: float, friction_velocity: float = 0.05) -> None:
        """friction_velocity v_s [rad/s] of the friction column; 0: no friction unknown."""
        self.nominal = nominal
        p0 = np.array(nominal.as_tuple())
        h = max(1, round(STENCIL_S / period))
        self.span = h * period                   # H [s]
        self.stride = max(1, round(ROW_SPACING_S / period))
        self.counters = np.zeros(6)
        self.angles = np.zeros((2 * h + 1, 2))   # the stencil's angles, oldest first
        self.sent = np.zeros(2 * h + delay_samples + 1)   # the torques sent, oldest first
        self.pending = np.zeros((SOLVE_EVERY, 7))
        p0 = np.append(p0, 0.0)                  # P1..P7 and c
        self.normal = np.zeros((8, 8))
        self.rhs = np.zeros(8)
        self.p_hat = p0.copy()
        self.p0 = p0
        scale = np.append(prior * p0[:7], FRICTION_PRIOR_STD)
        self.prior = np.diag((RESIDUAL_STD / scale) ** 2)
        self.friction_velocity = friction_velocity
        self.weights = triangle_weights(h)
        self._estimate = (None, nominal)
        self.reset()

    @property
    def arrays(self) -> tuple:
        return (self.counters, self.angles, self.sent, self.pending, self.normal, self.rhs,
                self.p_hat, self.p0, self.prior, self.weights)

    def reset(self) -> None:
        """Forget every row: P_hat back to the nominal model."""
        self.normal[:] = 0.0
        self.rhs[:] = 0.0
        self.p_hat[:] = self.p0
        self.counters[:] = 0.0

    def gap(self) -> None:
        """Note that the sample stream was interrupted: start the stencil afresh."""
        model_gap(self.counters)

    @property
    def rows(self) -> int:
        """Rows in the estimate so far."""
        return int(self.counters[ROWS])

    @property
    def estimate(self) -> PlantParams:
        """P_hat as plant parameters."""
        key = tuple(self.p_hat[:7])
        if key != self._estimate[0]:
            self._estimate = (key, PlantParams(*key))
        return self._estimate[1]

    def observe(self, arm_angle: float, pendulum_angle: float) -> None:
        """Take the angles [rad] received this step (a non-finite one is a gap)."""
        model_observe(self.counters, self.angles, float(arm_angle), float(pendulum_angle))

    def record(self, torque: float, applied: bool = True) -> None:
        """
        Record the motor torque [N m] commanded this step.

        `applied` False when the plant is known not to apply what was sent.
        """
        model_record(*self.arrays, self.span, self.stride, self.friction_velocity,
                     float(torque), bool(applied))

    def factors(self) -> tuple[float, ...]:
        """P_hat_i / P0_i [1]."""
        return tuple(float(v) for v in self.p_hat[:7] / self.p0[:7])


@njit
def model_gap(counters):
    counters[ANGLES] = 0.0
    counters[SENT] = 0.0
    counters[APPLIED_RUN] = 0.0    # torques recorded since the last one not applied


@njit
def _push(buffer, count, value):
    """Append to a history kept oldest first, dropping the oldest when full; new count."""
    n = buffer.shape[0]
    if count < n:
        buffer[count] = value
        return count + 1
    for i in range(n - 1):
        buffer[i] = buffer[i + 1]
    buffer[n - 1] = value
    return count


@njit
def model_observe(counters, angles, arm_angle, pendulum_angle):
    """OnlineModel.observe on its arrays."""
    if not (math.isfinite(arm_angle) and math.isfinite(pendulum_angle)):
        model_gap(counters)
        return
    count = int(counters[ANGLES])
    n = angles.shape[0]
    if count < n:
        angles[count, 0], angles[count, 1] = arm_angle, pendulum_angle
        count += 1
    else:
        for i in range(n - 1):
            angles[i, 0], angles[i, 1] = angles[i + 1, 0], angles[i + 1, 1]
        angles[n - 1, 0], angles[n - 1, 1] = arm_angle, pendulum_angle
    counters[ANGLES] = count


@njit
def model_record(counters, angles, sent, pending, normal, rhs, p_hat, p0, prior, weights,
                 span, stride, friction_velocity, torque, applied):
    # friction_velocity 0: no friction column (c stays 0 and P1..P7 are those of the
    # seven-unknown fit, bit for bit)
    """
    OnlineModel.record on its arrays.

    A row when the stencil is complete and every torque in it was applied, a solve every
    SOLVE_EVERY rows.
    """
    counters[SENT] = _push(sent, int(counters[SENT]), torque)
    counters[APPLIED_RUN] = counters[APPLIED_RUN] + 1.0 if applied else 0.0
    counters[STEPS] += 1.0
    if (int(counters[STEPS]) % stride or counters[ANGLES] < angles.shape[0]
            or counters[APPLIED_RUN] < sent.shape[0]):
        return
    h = (angles.shape[0] - 1) // 2
    a1, a2 = angles[0, 0], angles[0, 1]
    c1, c2 = angles[h, 0], angles[h, 1]
    b1, b2 = angles[2 * h, 0], angles[2 * h, 1]
    tau = 0.0
    for i in range(2 * h):
        tau += weights[i] * sent[i]
    row = pending[int(counters[PENDING])]
    row[0], row[1], row[2] = c2, (b1 - a1) / (2 * span), (b2 - a2) / (2 * span)
    row[3], row[4], row[5] = (b1 - 2 * c1 + a1) / span ** 2, (b2 - 2 * c2 + a2) / span ** 2, tau
    row[6] = math.tanh(row[1] / friction_velocity) if friction_velocity > 0.0 else 0.0
    counters[PENDING] += 1.0
    if counters[PENDING] >= SOLVE_EVERY:
        _update(counters, pending, normal, rhs, p_hat, p0, prior)


@njit
def _update(counters, pending, normal, rhs, p_hat, p0, prior):
    n_p = normal.shape[0]
    y = np.zeros((2, n_p))
    for n in range(int(counters[PENDING])):
        row = pending[n]
        regressor_into(y, row[0], row[1], row[2], row[3], row[4])
        y[0, FRICTION] = row[6]                     # arm row: u = Y P + c tanh(q1' / v_s)
        for i in range(n_p):
            for j in range(n_p):
                normal[i, j] += y[0, i] * y[0, j] + y[1, i] * y[1, j]
            rhs[i] += y[0, i] * row[5]              # pendulum row: right-hand side 0
    counters[ROWS] += counters[PENDING]
    counters[PENDING] = 0.0
    target = rhs.copy()
    for i in range(n_p):
        for j in range(n_p):
            target[i] += prior[i, j] * p0[j]
    p = _solve_spd(normal + prior, target)
    for i in range(7):
        p[i] = min(max(p[i], p0[i] / BOUND), p0[i] * BOUND)
    p[2] = min(p[2], math.sqrt(p[0] * p[3] / (1.0 + SINGULAR_MARGIN)))
    p[FRICTION] = min(max(p[FRICTION], 0.0), FRICTION_MAX)
    if _plausible(p):
        p_hat[:] = p


@njit
def _plausible(p):
    """Return whether PlantParams accepts p: finite, P1..P5 > 0, P6, P7 >= 0, P1 P4 > P3^2."""
    for i in range(p.shape[0]):
        if not math.isfinite(p[i]) or p[i] < 0.0 or (i < 5 and p[i] == 0.0):
            return False
    return p[0] * p[3] > p[2] ** 2


@njit
def _solve_spd(a, b):
    """Solve a x = b for a symmetric positive definite a (Cholesky); NaN when it is not."""
    n = b.shape[0]
    low = np.zeros((n, n))
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 0.0:
            return np.full(n, np.nan)
        low[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            v = a[i, j]
            for k in range(j):
                v -= low[i, k] * low[j, k]
            low[i, j] = v / low[j, j]
    x = b.copy()
    for i in range(n):
        for k in range(i):
            x[i] -= low[i, k] * x[k]
        x[i] /= low[i, i]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            x[i] -= low[k, i] * x[k]
        x[i] /= low[i, i]
    return x
