# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The two single-hidden-layer networks of eqs. (24)-(27) and their weight initialisation.

    F_hat = W_f^T phi_f(V_f^T x),   phi_f = tanh      (tansig in the paper)
    G_hat = W_g^T phi_g(V_g^T x),   phi_g = logistic  (logsig in the paper)
    x = [q2, q1', q2', 1]

The arm angle q1 is not an input: F and G do not depend on it (eq. 1 is invariant under a
rotation of the arm), and an input that does not matter only adds error where the arm
wanders from where the weights were fitted.

V_f, V_g are fixed, drawn uniformly in [-1, 1] from a seeded generator (reproducible); only
the output weights W adapt. Each network has its own features (README, slip 4: eq. (42)
prints phi(V_f^T x) for the G network).

Initialisation 'nominal' fits W0 by ridge-regularised least squares to the nominal model's
F and G over the whole region the supervisor lets the balance law act in (|q2| up to
fall_angle, |q2'| up to catch_velocity, |q1'| up to FIT_ARM_SPEED), so that G_hat starts
near the true G (about -11.5 at upright) instead of at the projection bound -G_min: with
100 Hz quantized sensors, 1/G_hat multiplies the measurement noise and an 11x gain error at
the start destabilises the loop. 'online' starts from the same fit and refits W0 at every
catch to a plant model the supervisor chooses (rip_controller.supervisor); the fit is linear
in the model's F and G at fixed sample states (`weight_fit`), so a refit is one product.
'zero' starts from W = 0 as the paper does.
"""

from __future__ import annotations

import numpy as np

from rip_core import libm, linalg
from rip_core.jit import njit
from rip_model.dynamics import affine_kernel
from rip_model.params import PlantParams

INPUTS = 4  # q2, dq1, dq2, bias

FIT_ARM_SPEED = 6.0   # rad/s, largest |q1'| of the fit region
FIT_SAMPLES = 4000
INNER_FRACTION = 0.25
FIT_RIDGE = 1e-3


def input_weights(hidden: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(V_f, V_g), each INPUTS x hidden, uniform in [-1, 1]."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.0, 1.0, (INPUTS, hidden)), rng.uniform(-1.0, 1.0, (INPUTS, hidden))


def f_features(v_f: np.ndarray, x: np.ndarray) -> np.ndarray:
    return libm.tanh(linalg.matmul(x, v_f))


def g_features(v_g: np.ndarray, x: np.ndarray) -> np.ndarray:
    return libm.logistic(linalg.matmul(x, v_g))


def network_inputs(states: np.ndarray) -> np.ndarray:
    """Rows [q2, dq1, dq2, 1] for an (N, 4) array of states (q1, q2, dq1, dq2)."""
    states = np.atleast_2d(states)
    return np.hstack([states[:, 1:], np.ones((states.shape[0], 1))])


def fit_region(pendulum_angle: float, pendulum_speed: float) -> tuple[tuple[float, float], ...]:
    """Return the sampling box of the nominal fit for states (q1, q2, dq1, dq2) [rad, rad/s]."""
    return ((0.0, 0.0), (-pendulum_angle, pendulum_angle), (-FIT_ARM_SPEED, FIT_ARM_SPEED),
            (-pendulum_speed, pendulum_speed))


def weight_fit(v_f: np.ndarray, v_g: np.ndarray, region: tuple[tuple[float, float], ...],
               seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """
    Return (states, fit_map) of the ridge least-squares fit of W0 over `region`.

    states (FIT_SAMPLES, 4): the sample states (q1, q2, dq1, dq2) [rad, rad/s]; fit_map
    (FIT_SAMPLES, 2m): row i holds what sample i's F [rad/s^2] adds to W_f0 (its first m
    entries) and its G [rad/(s^2 N m)] to W_g0 (its last m). The fit is linear in the
    targets, so W0 of any plant model is one product (`fit_output_weights`), cheap enough
    for the step at a catch.
    """
    rng = np.random.default_rng(seed)
    lo = np.array([r[0] for r in region])
    hi = np.array([r[1] for r in region])
    # half the samples cover the whole region, half its central part (INNER_FRACTION of
    # each range), where balance spends nearly all its time and accuracy matters most
    outer = rng.uniform(lo, hi, (FIT_SAMPLES // 2, 4))
    inner = rng.uniform(INNER_FRACTION * lo, INNER_FRACTION * hi, (FIT_SAMPLES // 2, 4))
    states = np.vstack([outer, inner])
    states[0] = 0.0  # the upright rest point itself
    x = network_inputs(states)

    def ridge_map(phi: np.ndarray) -> np.ndarray:
        a = linalg.matmul(phi.T, phi) + FIT_RIDGE * len(phi) * np.eye(phi.shape[1])
        return linalg.solve(a, np.ascontiguousarray(phi.T))

    fit_map = np.vstack([ridge_map(f_features(v_f, x)), ridge_map(g_features(v_g, x))])
    return states, np.ascontiguousarray(fit_map.T)


@njit
def fit_output_weights(w0, states, fit_map, P1, P2, P3, P4, P5, P6, P7):
    """Write into w0 = [W_f0, W_g0] the fit (`weight_fit`) of the model P's F and G."""
    m = fit_map.shape[1] // 2
    w0[:] = 0.0
    for i in range(states.shape[0]):
        f1, f2, g1, g2 = affine_kernel(P1, P2, P3, P4, P5, P6, P7, states[i, 1],
                                       states[i, 2], states[i, 3])
        for j in range(m):
            w0[j] += fit_map[i, j] * (f1 + f2)
            w0[m + j] += fit_map[i, m + j] * (g1 + g2)


def fitted_weights(model: PlantParams, states: np.ndarray,
                   fit_map: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(W_f0, W_g0) of the model with the fit (states, fit_map) of `weight_fit`."""
    w0 = np.zeros(fit_map.shape[1])
    fit_output_weights(w0, states, fit_map, *model.as_tuple())
    m = len(w0) // 2
    return w0[:m].copy(), w0[m:].copy()


def fit_nominal_weights(model: PlantParams, v_f: np.ndarray, v_g: np.ndarray,
                        region: tuple[tuple[float, float], ...], seed: int = 0
                        ) -> tuple[np.ndarray, np.ndarray]:
    """(W_f0, W_g0) fitting the model's F and G over `region` (ridge least squares)."""
    return fitted_weights(model, *weight_fit(v_f, v_g, region, seed))
