# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Equations of motion of the Furuta pendulum, eq. (1) of the paper, derived from the Lagrangian.

Conventions (a spec sheet; every module of the stack uses them):

    state x = (q1, q2, dq1, dq2)
      q1   arm_angle          [rad]   positive counter-clockwise seen from above, 0 at start
      q2   pendulum_angle     [rad]   0 upright (unstable), +-pi hanging; continuous, unwrapped
      dq1  arm_velocity       [rad/s]
      dq2  pendulum_velocity  [rad/s]
    torque u       [N m]  on the arm, positive accelerates q1 positively
    disturbance d  [N m]  on the pendulum joint, positive accelerates q2 positively

Model: M(q) q'' + C(q, q') q' + g(q) + f_v(q') = [u, d], with

    M = [[P1 + P2 sin^2 q2, P3 cos q2],
         [P3 cos q2,        P4       ]]
    C = [[ 1/2 P2 sin(2 q2) dq2,  1/2 P2 sin(2 q2) dq1 - P3 sin(q2) dq2],
         [-1/2 P2 sin(2 q2) dq1,  0                                   ]]
    g = [0, -P5 sin q2]          (potential energy P5 cos q2: maximal upright)
    f_v = [P6 dq1, P7 dq2]

The C(1,2) entry has P3 where the paper's text prints P4 (README, slip 1); the Christoffel
symbols of M give P3 and only then is energy conserved without friction.

The paper's affine form (eqs. 4-10) is q1'' = f1 + g1 u, q2'' = f2 + g2 u, and the filtered
error dynamics (19) use F = f1 + f2 and G = g1 + g2. In H2 (eq. 9) gravity enters as
+P5 sin q2 (README, slip 2).
"""

from __future__ import annotations

import math

import numpy as np

from rip_core import linalg
from rip_core.jit import njit
from rip_model.effects import deadzone_torque, dry_friction
from rip_model.params import PlantParams

State = tuple[float, float, float, float]


def mass_matrix(p: PlantParams, pendulum_angle: float) -> np.ndarray:
    """M(q) of eq. (1) [kg m^2]."""
    s, c = math.sin(pendulum_angle), math.cos(pendulum_angle)
    return np.array([[p.P1 + p.P2 * s * s, p.P3 * c],
                     [p.P3 * c, p.P4]])


def coriolis_matrix(p: PlantParams, pendulum_angle: float, arm_velocity: float,
                    pendulum_velocity: float) -> np.ndarray:
    """C(q, q') of eq. (1) from the Christoffel symbols of M [kg m^2/s]."""
    s2 = 0.5 * p.P2 * math.sin(2.0 * pendulum_angle)
    s = math.sin(pendulum_angle)
    return np.array([[s2 * pendulum_velocity, s2 * arm_velocity - p.P3 * s * pendulum_velocity],
                     [-s2 * arm_velocity, 0.0]])


def gravity_vector(p: PlantParams, pendulum_angle: float) -> np.ndarray:
    """g(q) = dU/dq with U = P5 cos q2 [N m]."""
    return np.array([0.0, -p.P5 * math.sin(pendulum_angle)])


def friction_vector(p: PlantParams, arm_velocity: float, pendulum_velocity: float) -> np.ndarray:
    """Viscous friction f_v(q') [N m]."""
    return np.array([p.P6 * arm_velocity, p.P7 * pendulum_velocity])


@njit
def _accelerations(P1, P2, P3, P4, P5, P6, P7, q2, dq1, dq2, u, d):
    s, c = math.sin(q2), math.cos(q2)
    m11 = P1 + P2 * s * s
    m12 = P3 * c
    det = m11 * P4 - m12 * m12
    p2sc = P2 * s * c
    h1 = u - 2.0 * p2sc * dq1 * dq2 + P3 * s * dq2 * dq2 - P6 * dq1  # eq. (8) + u
    h2 = d + p2sc * dq1 * dq1 + P5 * s - P7 * dq2                    # eq. (9) + d
    return (P4 * h1 - m12 * h2) / det, (m11 * h2 - m12 * h1) / det


@njit
def rk4_kernel(P1, P2, P3, P4, P5, P6, P7, q1, q2, w1, w2, u, d, dt):
    """One RK4 step of the state (q1, q2, w1, w2) with u, d held; see integrate.rk4_step."""
    h = 0.5 * dt
    a1, b1 = _accelerations(P1, P2, P3, P4, P5, P6, P7, q2, w1, w2, u, d)
    w1b, w2b = w1 + h * a1, w2 + h * b1
    a2, b2 = _accelerations(P1, P2, P3, P4, P5, P6, P7, q2 + h * w2, w1b, w2b, u, d)
    w1c, w2c = w1 + h * a2, w2 + h * b2
    a3, b3 = _accelerations(P1, P2, P3, P4, P5, P6, P7, q2 + h * w2b, w1c, w2c, u, d)
    w1d, w2d = w1 + dt * a3, w2 + dt * b3
    a4, b4 = _accelerations(P1, P2, P3, P4, P5, P6, P7, q2 + dt * w2c, w1d, w2d, u, d)
    k = dt / 6.0
    return (q1 + k * (w1 + 2.0 * w1b + 2.0 * w1c + w1d),
            q2 + k * (w2 + 2.0 * w2b + 2.0 * w2c + w2d),
            w1 + k * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
            w2 + k * (b1 + 2.0 * b2 + 2.0 * b3 + b4))


@njit
def _plant_accelerations(P1, P2, P3, P4, P5, P6, P7, coulomb_arm, coulomb_pendulum,
                         stiction_ratio, arm_spring, q1, q2, w1, w2, u, d):
    """Eq. (1) with dry friction and the cable as torques on the joints (rip_model.effects)."""
    return _accelerations(P1, P2, P3, P4, P5, P6, P7, q2, w1, w2,
                          u - dry_friction(coulomb_arm, stiction_ratio, w1) - arm_spring * q1,
                          d - dry_friction(coulomb_pendulum, stiction_ratio, w2))


@njit
def plant_rk4_kernel(P1, P2, P3, P4, P5, P6, P7, coulomb_arm, coulomb_pendulum, stiction_ratio,
                     deadzone, arm_spring, q1, q2, w1, w2, u, d, dt):
    """
    One RK4 step of the true plant: eq. (1) and the rig's effects (rip_model.effects).

    The command u goes through the dead-zone once for the step; dry friction and the cable
    enter as torques on the joints at each stage. With every effect zero it is rk4_kernel's
    step to the bit (the same operations, each effect adding an exact 0).
    """
    u = deadzone_torque(u, deadzone)
    e = (coulomb_arm, coulomb_pendulum, stiction_ratio, arm_spring)
    h = 0.5 * dt
    a1, b1 = _plant_accelerations(P1, P2, P3, P4, P5, P6, P7, *e, q1, q2, w1, w2, u, d)
    w1b, w2b = w1 + h * a1, w2 + h * b1
    a2, b2 = _plant_accelerations(P1, P2, P3, P4, P5, P6, P7, *e, q1 + h * w1, q2 + h * w2,
                                  w1b, w2b, u, d)
    w1c, w2c = w1 + h * a2, w2 + h * b2
    a3, b3 = _plant_accelerations(P1, P2, P3, P4, P5, P6, P7, *e, q1 + h * w1b, q2 + h * w2b,
                                  w1c, w2c, u, d)
    w1d, w2d = w1 + dt * a3, w2 + dt * b3
    a4, b4 = _plant_accelerations(P1, P2, P3, P4, P5, P6, P7, *e, q1 + dt * w1c, q2 + dt * w2c,
                                  w1d, w2d, u, d)
    k = dt / 6.0
    return (q1 + k * (w1 + 2.0 * w1b + 2.0 * w1c + w1d),
            q2 + k * (w2 + 2.0 * w2b + 2.0 * w2c + w2d),
            w1 + k * (a1 + 2.0 * a2 + 2.0 * a3 + a4),
            w2 + k * (b1 + 2.0 * b2 + 2.0 * b3 + b4))


def accelerations(p: PlantParams, state: State, torque: float,
                  disturbance: float = 0.0) -> tuple[float, float]:
    """
    Return the joint accelerations q1'', q2'' [rad/s^2] for arm torque u, pendulum torque d.

    Scalar closed form of M^-1 ([u, d] - C q' - g - f_v), compiled (rip_core.jit) because it
    is the hot path of every simulation. Tests tie it to the matrix functions above.
    """
    return _accelerations(p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, float(state[1]),
                          float(state[2]), float(state[3]), float(torque), float(disturbance))


def affine_terms(p: PlantParams, state: State) -> tuple[float, float, float, float]:
    """(f1, f2, g1, g2) of eqs. (6), (7), (10): q1'' = f1 + g1 u, q2'' = f2 + g2 u."""
    return affine_kernel(p.P1, p.P2, p.P3, p.P4, p.P5, p.P6, p.P7, float(state[1]),
                         float(state[2]), float(state[3]))


@njit
def affine_kernel(P1, P2, P3, P4, P5, P6, P7, q2, dq1, dq2):
    """`affine_terms` on plain numbers (compiled callers)."""
    f1, f2 = _accelerations(P1, P2, P3, P4, P5, P6, P7, q2, dq1, dq2, 0.0, 0.0)
    c = math.cos(q2)
    m11 = P1 + P2 * (1.0 - c * c)
    m12 = P3 * c
    det = m11 * P4 - m12 * m12
    return f1, f2, P4 / det, -m12 / det


def lumped_drift_and_gain(p: PlantParams, state: State) -> tuple[float, float]:
    """
    (F, G) of eq. (19): F = f1 + f2 [rad/s^2], G = g1 + g2 [rad/(s^2 N m)].

    G < 0 exactly where P3 cos q2 > P4, i.e. |q2| < arccos(P4/P3) (Remark 1, eq. 19a).
    """
    f1, f2, g1, g2 = affine_terms(p, state)
    return f1 + f2, g1 + g2


def total_energy(p: PlantParams, state: State) -> float:
    """Kinetic plus potential energy [J]; potential P5 cos q2 (zero at horizontal pendulum)."""
    _, q2, dq1, dq2 = state
    m = mass_matrix(p, q2)
    v = np.array([dq1, dq2])
    return 0.5 * float(linalg.matmul(linalg.matmul(v, m), v)) + p.P5 * math.cos(q2)


def pendulum_energy(p: PlantParams, pendulum_angle: float, pendulum_velocity: float) -> float:
    """
    Energy of the pendulum alone with the arm held still [J]: 0 at upright rest, -2 P5 hanging.

    The quantity the energy swing-up drives to zero.
    """
    return 0.5 * p.P4 * pendulum_velocity ** 2 + p.P5 * (math.cos(pendulum_angle) - 1.0)


def linearize(p: PlantParams, state: State, torque: float = 0.0,
              step: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Return (A, B) of x' = A x + B u around (state, torque), by central differences."""
    def rhs(x: np.ndarray, u: float) -> np.ndarray:
        a1, a2 = accelerations(p, tuple(x), u)
        return np.array([x[2], x[3], a1, a2])

    x0 = np.asarray(state, dtype=float)
    a = np.zeros((4, 4))
    for i in range(4):
        dx = np.zeros(4)
        dx[i] = step
        a[:, i] = (rhs(x0 + dx, torque) - rhs(x0 - dx, torque)) / (2.0 * step)
    b = (rhs(x0, torque + step) - rhs(x0, torque - step)) / (2.0 * step)
    return a, b.reshape(4, 1)
