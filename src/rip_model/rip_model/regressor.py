# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The equations of motion of rip_model.dynamics written linear in P = (P1, ..., P7).

    M(q) q'' + C(q, q') q' + g(q) + f_v(q') = [u, d]

with s = sin q2, c = cos q2, row by row (the entries of M, C, g, f_v of rip_model.dynamics
collected per parameter):

    arm       u = P1 q1'' + P2 (s^2 q1'' + 2 s c q1' q2') + P3 (c q2'' - s q2'^2) + P6 q1'
    pendulum  d = P2 (-s c q1'^2) + P3 c q1'' + P4 q2'' - P5 s + P7 q2'

so [u, d] = Y(q, q', q'') P with the 2 x 7 regressor

    Y = [[q1'', s^2 q1'' + 2 s c q1' q2', c q2'' - s q2'^2, 0,    0,  q1', 0  ],
         [0,    -s c q1'^2,               c q1'',           q2'', -s, 0,   q2']]

The pendulum row has no input on the rig (d = 0): it fixes the ratios of P2..P5, P7, and the
arm row, where the torque enters, fixes the scale. q1 itself does not appear (the model is
invariant to the arm's rotation).
"""

from __future__ import annotations

import math

import numpy as np

from rip_core import libm, linalg
from rip_core.jit import njit

NAMES = ('P1', 'P2', 'P3', 'P4', 'P5', 'P6', 'P7')


def regressor(q2, dq1, dq2, ddq1, ddq2) -> np.ndarray:
    """Y for n samples: arrays of shape (n,) -> (n, 2, 7); row 0 arm, row 1 pendulum."""
    q2, dq1, dq2, ddq1, ddq2 = (np.asarray(v, dtype=float) for v in (q2, dq1, dq2, ddq1, ddq2))
    shape = np.broadcast(q2, dq1, dq2, ddq1, ddq2).shape
    y = np.zeros(shape + (2, 7))
    _regressor_rows(y.reshape(-1, 2, 7), *(np.broadcast_to(v, shape).reshape(-1)
                                           for v in (q2, dq1, dq2, ddq1, ddq2)))
    return y


@njit
def _regressor_rows(y, q2, dq1, dq2, ddq1, ddq2):
    for i in range(q2.shape[0]):
        regressor_into(y[i], q2[i], dq1[i], dq2[i], ddq1[i], ddq2[i])


@njit
def regressor_into(y, q2, dq1, dq2, ddq1, ddq2):
    """Write the 2 x 7 Y of one sample into `y` (zeros where Y has none)."""
    s, c = math.sin(q2), math.cos(q2)
    y[0, 0] = ddq1
    y[0, 1] = s * s * ddq1 + 2.0 * s * c * dq1 * dq2
    y[0, 2] = c * ddq2 - s * dq2 * dq2
    y[0, 5] = dq1
    y[1, 1] = -s * c * dq1 * dq1
    y[1, 2] = c * ddq1
    y[1, 3] = ddq2
    y[1, 4] = -s
    y[1, 6] = dq2


def generalized_forces(p, q2, dq1, dq2, ddq1, ddq2) -> np.ndarray:
    """Y(q, q', q'') P: the (n, 2) joint torques [u, d] [N m] that produce these motions."""
    return linalg.matmul(regressor(q2, dq1, dq2, ddq1, ddq2), np.asarray(p, dtype=float))


def regressor_jacobian(q2, dq1, dq2) -> np.ndarray:
    """
    Return d Y / d (q1', q2', q1'', q2'') for n samples: (n, 2, 4, 7).

    Y is affine in the accelerations and quadratic in the velocities; the fit uses this to
    take the noise of the differentiated angles out of the normal equations (errors in the
    variables shrink a least-squares estimate otherwise: the pendulum row's right-hand side
    is zero, so noise in Y pulls every P towards zero).
    """
    q2, dq1, dq2 = (np.asarray(v, dtype=float) for v in (q2, dq1, dq2))
    s, c = libm.sin(q2), libm.cos(q2)
    j = np.zeros(q2.shape + (2, 4, 7))
    j[..., 0, 0, 1] = 2.0 * s * c * dq2      # arm row, d/d q1'
    j[..., 0, 0, 5] = 1.0
    j[..., 0, 1, 1] = 2.0 * s * c * dq1      # arm row, d/d q2'
    j[..., 0, 1, 2] = -2.0 * s * dq2
    j[..., 0, 2, 0] = 1.0                    # arm row, d/d q1''
    j[..., 0, 2, 1] = s * s
    j[..., 0, 3, 2] = c                      # arm row, d/d q2''
    j[..., 1, 0, 1] = -2.0 * s * c * dq1     # pendulum row, d/d q1'
    j[..., 1, 1, 6] = 1.0                    # pendulum row, d/d q2'
    j[..., 1, 2, 2] = c                      # pendulum row, d/d q1''
    j[..., 1, 3, 3] = 1.0                    # pendulum row, d/d q2''
    return j
