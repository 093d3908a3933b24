"""Online estimate of the plant's P1..P7 from the angles the controller receives and the
torques it sends: the swing-up and the catch test work with the plant as it is, not as the
nominal model says.

Why: a Furuta pendulum's swing-up and catch depend on its model far more than the balance
law does. With the arm-pendulum coupling strong (P3^2 close to P1 P4, so M is nearly
singular at hanging), the arm answers a torque several times faster than the nominal model
predicts; the swing-up, which realises an arm acceleration through the model, then drives
the arm far harder than it asks, the arm's speed throws the pendulum back from the
horizontal (the centrifugal term P2 sin q2 cos q2 q1'^2 of eq. 1) and the pumping stalls.
With the coupling weak, the nominal model overstates how hard the arm can brake the
pendulum, and a catch test on it accepts a pendulum that will fall. Both need the plant's
own P, and the swing-up itself excites every one of them.

Equations: eq. (1) is linear in P (rip_sim.regressor), Y(q, q', q'') P = [u, 0]. The
derivatives come from the measured angles by central differences over +-H (H =
STENCIL_S, rounded to whole periods h = H / T), centred on sample m - h:
    q'  = (q[m] - q[m - 2h]) / (2H),   q'' = (q[m] - 2 q[m - h] + q[m - 2h]) / H^2.
The second difference is the acceleration averaged with the triangle (H - |s|) / H^2 over
+-H, so the torque on the right-hand side is the torques of the 2h periods in between
averaged with the same triangle (`triangle_weights`; exact for a piecewise-constant
acceleration), and Y is evaluated at the centre. A 2 x 7 block per sample; with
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
(the supervisor's actuator check) adds no row.

Estimate: ridge regression towards the nominal model,
    P_hat = argmin  sum_rows |Y P - tau|^2 / sigma_r^2 + sum_i ((P_i - P0_i) / (prior P0_i))^2
with sigma_r = RESIDUAL_STD [N m] the assumed residual per row and `prior` the relative
standard deviation of the nominal values (online_model_prior): with no data, P_hat = P0;
with a few hundred rows of swing-up the data decide. Solved every SOLVE_EVERY rows (a 7 x 7
system). The estimate is clipped into [P0 / BOUND, BOUND P0] entry by entry, and P3 is
lowered where needed to keep M positive definite at every angle, P1 P4 >= P3^2 (1 +
SINGULAR_MARGIN) (a plant near that edge has an arm that a torque moves almost without
inertia at hanging; the estimate must be able to get close to it).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from rip_sim.errors import ParameterError
from rip_sim.params import PlantParams
from rip_sim.regressor import NAMES, regressor

STENCIL_S = 0.04         # H, half-width of the difference stencil [s]
RESIDUAL_STD = 0.2       # sigma_r, assumed residual of one row [N m]
SOLVE_EVERY = 5          # rows between two solves
BOUND = 3.0              # estimates stay within [P0 / BOUND, BOUND P0]
SINGULAR_MARGIN = 0.01   # P1 P4 must exceed P3^2 by this fraction


def triangle_weights(h: int) -> np.ndarray:
    """Weights of the 2h period torques in a second difference over +-h periods: the
    integral of the triangle (h - |s|) / h^2 over each period [1]; they sum to 1."""
    def primitive(s: float) -> float:
        return (h * s - 0.5 * s * abs(s)) / h ** 2
    edges = np.arange(-h, h + 1, dtype=float)
    return np.array([primitive(b) - primitive(a) for a, b in zip(edges[:-1], edges[1:])])


class OnlineModel:
    """Call `observe` with each step's received angles, then `record` with the torque sent
    (and whether it is the torque applied); `estimate` is the current P_hat."""

    def __init__(self, nominal: PlantParams, period: float, delay_samples: int,
                 prior: float) -> None:
        self.nominal = nominal
        self._p0 = np.array([getattr(nominal, n) for n in NAMES])
        self._h = max(1, round(STENCIL_S / period))
        self._span = self._h * period          # H [s]
        self._delay = delay_samples
        self._weights = triangle_weights(self._h)
        self._prior = np.diag((RESIDUAL_STD / (prior * self._p0)) ** 2)
        self.reset()

    def reset(self) -> None:
        """Forget every row: P_hat back to the nominal model."""
        self._normal = np.zeros((7, 7))
        self._rhs = np.zeros(7)
        self._pending: list[tuple[float, ...]] = []
        self.rows = 0
        self.estimate = self.nominal
        self.gap()

    def gap(self) -> None:
        """The sample stream was interrupted: start the stencil afresh."""
        self._angles: deque[tuple[float, float]] = deque(maxlen=2 * self._h + 1)
        self._sent: deque[float] = deque(maxlen=2 * self._h + self._delay + 1)
        self._valid: deque[bool] = deque(maxlen=2 * self._h + self._delay + 1)

    def observe(self, arm_angle: float, pendulum_angle: float) -> None:
        """The angles [rad] received this step (a non-finite one is a gap)."""
        if math.isfinite(arm_angle) and math.isfinite(pendulum_angle):
            self._angles.append((arm_angle, pendulum_angle))
        else:
            self.gap()

    def record(self, torque: float, applied: bool = True) -> None:
        """The torque [N m] sent this step; `applied` False when the plant is known not to
        apply what was sent."""
        self._sent.append(torque)
        self._valid.append(applied)
        if len(self._angles) < self._angles.maxlen or len(self._sent) < self._sent.maxlen:
            return
        window = list(self._valid)[:2 * self._h]
        if not all(window):
            return
        (a1, a2), (c1, c2), (b1, b2) = self._angles[0], self._angles[self._h], self._angles[-1]
        span = self._span
        tau = float(np.dot(self._weights, list(self._sent)[:2 * self._h]))
        self._pending.append((c2, (b1 - a1) / (2 * span), (b2 - a2) / (2 * span),
                              (b1 - 2 * c1 + a1) / span ** 2, (b2 - 2 * c2 + a2) / span ** 2,
                              tau))
        if len(self._pending) >= SOLVE_EVERY:
            self._update()

    def _update(self) -> None:
        rows = np.array(self._pending)
        self._pending.clear()
        y = regressor(*rows[:, :5].T)                 # (n, 2, 7)
        self._normal += np.einsum('nri,nrj->ij', y, y)
        self._rhs += y[:, 0, :].T @ rows[:, 5]        # pendulum row: right-hand side 0
        self.rows += len(rows)
        p = np.linalg.solve(self._normal + self._prior, self._rhs + self._prior @ self._p0)
        p = np.clip(p, self._p0 / BOUND, self._p0 * BOUND)
        p[2] = min(p[2], math.sqrt(p[0] * p[3] / (1.0 + SINGULAR_MARGIN)))
        try:
            self.estimate = PlantParams(*(float(v) for v in p))
        except ParameterError:
            return

    def factors(self) -> tuple[float, ...]:
        """P_hat_i / P0_i [1]."""
        return tuple(getattr(self.estimate, n) / p0 for n, p0 in zip(NAMES, self._p0))
