# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Balance/tracking laws: the exact-model law (20), the adaptive neural law (31) and LQR.

Both compute the arm torque u [N m] from the measured state, the arm reference and the
filtered error y of eq. (17), using

    y' = k1 e1' + k2 e2' + q_d1'' - F - G u                               (19)

Exact law (20):    u = (k1 e1' + k2 e2' + q_d1'' - F + k3 y) / G
                   gives y' = -k3 y on the true model.
Adaptive law (31): u = (k1 e1' + k2 e2' + q_d1'' - F_hat + k3 y + u_s) / G_hat
                   with F_hat, G_hat from the networks of `neural`, the update laws of
                   `gains` (signs: README, slip 5), G_hat <= -G_min by projection (Remark 2)
                   and the bounded robust term u_s = eta tanh(y / robust_width).

The weights are integrated with forward Euler over the control period; they move only in
periods where the law's own torque was applied (kernels: saturation-aware adaptation).

LQR (`law: lqr`): the discrete LQR of rip_controller.lqr on the error state, the baseline
that needs neither F nor G, only the nominal linear model at upright.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from rip_controller import lqr
from rip_controller.gains import ControllerParams
from rip_controller.kernels import adaptive_step
from rip_controller.neural import fit_region, fitted_weights, input_weights, weight_fit
from rip_controller.tracking import error_kernel, wrap_angle
from rip_core.jit import njit
from rip_model.dynamics import affine_kernel
from rip_model.params import PlantParams


@dataclass
class LawOutput:
    torque: float    # N m, saturated to u_max
    y: float         # rad/s
    e1: float        # rad
    e2: float        # rad
    F_hat: float     # rad/s^2 (the nominal F for the exact law, NaN for LQR)
    G_hat: float     # rad/(s^2 N m) (the nominal G for the exact law, NaN for LQR)
    raw_torque: float = math.nan   # N m, before saturation


@njit
def saturate(u, limit):
    """Clamp to +-limit; a non-finite value passes through for the supervisor to catch."""
    return max(-limit, min(limit, u)) if math.isfinite(u) else u


class ExactModelLaw:
    """Eq. (20) on the nominal model: the baseline that knows F and G."""

    weight_norms = (0.0, 0.0)

    def reset(self, params: ControllerParams) -> None:
        pass

    def step(self, params: ControllerParams, state, reference, dt: float,
             adapt: bool = True) -> LawOutput:
        p = params
        return LawOutput(*exact_law(np.array(p.model.as_tuple()), p.k1, p.k2, p.k3, p.u_max,
                                    *_numbers(state, reference)))


def _numbers(state, reference) -> tuple[float, ...]:
    return (float(state[0]), float(state[1]), float(state[2]), float(state[3]),
            float(reference[0]), float(reference[1]), float(reference[2]))


@njit
def exact_law(model, k1, k2, k3, u_max, q1, q2, dq1, dq2, q_d, dq_d, ddq_d):
    """ExactModelLaw.step: (u, y, e1, e2, F, G, u_raw)."""
    e1, e2, de1, de2 = error_kernel(q1, q2, dq1, dq2, q_d, dq_d)
    y = k1 * e1 + k2 * e2 + de1 + de2                                   # eq. (17)
    f1, f2, g1, g2 = affine_kernel(model[0], model[1], model[2], model[3], model[4],
                                   model[5], model[6], wrap_angle(q2), dq1, dq2)
    f, g = f1 + f2, g1 + g2
    u = (k1 * de1 + k2 * de2 + ddq_d - f + k3 * y) / g                   # eq. (20)
    return saturate(u, u_max), y, e1, e2, f, g, u


def lqr_design(params: ControllerParams) -> lqr.LqrDesign:
    """Return the LQR of `params` (nominal model, control period, weights)."""
    return lqr.design(params.model, 1.0 / params.control_rate,
                      (params.lqr_q_arm, params.lqr_q_pendulum, params.lqr_q_arm_velocity,
                       params.lqr_q_pendulum_velocity), params.lqr_r)


def lqr_error(params: ControllerParams, state, reference) -> tuple[float, float, float, float]:
    """
    LQR error state (q1 - q_d, q2, q1' - q_d', q2').

    The arm part is clipped to +-lqr_arm_error_max so that an arm far from its reference cannot
    saturate the catch. The clip bounds what the arm term can hold against a constant lean:
    with the pendulum encoder reading delta at true upright the LQR's equilibrium is
    q1 - q_d = -(K_q2 / K_q1) delta (about -19 delta with the default weights), which exists
    only inside the clip; beyond it the arm drifts on until the offset estimate or the arm
    limit stops it.
    """
    return lqr_error_kernel(params.lqr_arm_error_max, *_numbers(state, reference)[:6])


@njit
def lqr_error_kernel(arm_error_max, q1, q2, dq1, dq2, q_d, dq_d):
    """`lqr_error` on plain numbers."""
    return (max(-arm_error_max, min(arm_error_max, q1 - q_d)), wrap_angle(q2), dq1 - dq_d,
            dq2)


class LqrLaw:
    """u = u_ff - K (x - x_ref), the discrete LQR of rip_controller.lqr."""

    weight_norms = (0.0, 0.0)

    def __init__(self, params: ControllerParams) -> None:
        self._key = None
        self.reset(params)

    def reset(self, params: ControllerParams) -> None:
        key = (params.model, params.control_rate, params.lqr_q_arm, params.lqr_q_pendulum,
               params.lqr_q_arm_velocity, params.lqr_q_pendulum_velocity, params.lqr_r)
        if key != self._key:
            self.design = lqr_design(params)
            self._key = key

    def step(self, params: ControllerParams, state, reference, dt: float,
             adapt: bool = True) -> LawOutput:
        self.reset(params)   # a live change of the weights redesigns (microseconds)
        p = params
        return LawOutput(*lqr_law(self.design.gain, self.design.arm_feedforward, p.k1, p.k2,
                                  p.u_max, p.lqr_arm_error_max, *_numbers(state, reference)))


@njit
def lqr_law(gain, arm_feedforward, k1, k2, u_max, arm_error_max, q1, q2, dq1, dq2, q_d,
            dq_d, ddq_d):
    """LqrLaw.step: (u, y, e1, e2, NaN, NaN, u_raw)."""
    e1, e2, de1, de2 = error_kernel(q1, q2, dq1, dq2, q_d, dq_d)
    err = lqr_error_kernel(arm_error_max, q1, q2, dq1, dq2, q_d, dq_d)
    u = arm_feedforward * ddq_d - (gain[0] * err[0] + gain[1] * err[1] + gain[2] * err[2]
                                   + gain[3] * err[3])
    y = k1 * e1 + k2 * e2 + de1 + de2
    return saturate(u, u_max), y, e1, e2, math.nan, math.nan, u


class AdaptiveNeuralLaw:
    """
    Eq. (31) with the two adaptive networks; `reset` re-initialises the weights to W0.

    The per-step arithmetic is `kernels.adaptive_step` (compiled when numba is present).
    """

    def __init__(self, params: ControllerParams) -> None:
        self._structure = None
        self.reset(params)

    def reset(self, params: ControllerParams) -> None:
        # the fit region follows fall_angle and catch_velocity as they were when the law was
        # built: a live change of those must not refit (a stall) nor reset the weights
        structure = (params.hidden_neurons, params.nn_seed, params.weight_init, params.model)
        if structure != self._structure:
            m = params.hidden_neurons
            v_f, v_g = input_weights(m, params.nn_seed)
            fit = (m, params.nn_seed, params.fall_angle, params.catch_velocity)
            if params.weight_init == 'zero':
                w_f0, w_g0 = np.zeros(m), np.zeros(m)
            else:
                w_f0, w_g0 = nominal_weights(params.model, *fit)
            # what a catch refits W0 with (weight_init online; none otherwise)
            self._fit = weight_fit_arrays(*fit) if params.weight_init == 'online' else NO_FIT
            self.v_f, self.v_g = v_f, v_g
            self._v = np.ascontiguousarray(np.hstack([v_f, v_g]))
            self._initial = np.concatenate([w_f0, w_g0])
            self._w0 = self._initial.copy()
            self._m = m
            self._structure = structure
            self._w = self._w0.copy()
            self._x = np.ones(len(self._v))
            self._phi = np.zeros(2 * self._m)
        self._w0[:] = self._initial     # a catch's refit (weight_init online) is forgotten
        reset_weights(self._w, self._w0, self._x, self._phi)

    @property
    def arrays(self) -> tuple:
        """(x, V, W, W0, phi): the law's state as the compiled step takes it."""
        return self._x, self._v, self._w, self._w0, self._phi

    @property
    def fit_arrays(self) -> tuple:
        """(states, fit_map) of `neural.weight_fit` for a catch's refit; NO_FIT unless online."""
        return self._fit

    @property
    def weight_norms(self) -> tuple[float, float]:
        """(|W_f|, |W_g|)."""
        return weight_norm_pair(self._w, self._m)

    @property
    def w_f(self) -> np.ndarray:
        return self._w[:self._m]

    @property
    def w_g(self) -> np.ndarray:
        return self._w[self._m:]

    @property
    def phi_f(self) -> np.ndarray:
        """F features of the last step."""
        return self._phi[:self._m]

    @property
    def phi_g(self) -> np.ndarray:
        """G features of the last step."""
        return self._phi[self._m:]

    def step(self, params: ControllerParams, state, reference, dt: float,
             adapt: bool = True) -> LawOutput:
        """
        Compute one step of the law.

        `adapt` false holds the weights this period (the caller knows the torque will not be
        applied as computed).
        """
        p = params
        out = adaptive_law(*self.arrays, self._m, p.k1, p.k2, p.k3, p.K_f, p.K_g, p.k_wf,
                           p.k_wg, p.G_min, p.eta, p.robust_width, p.u_max,
                           *_numbers(state, reference), float(dt), bool(adapt))
        return LawOutput(*out[:7])


def _read_only(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    for a in arrays:
        a.flags.writeable = False
    return arrays


# no refit (weight_init nominal or zero, the exact and LQR laws): empty and read-only like
# weight_fit_arrays, so that one compiled step serves every law
NO_FIT = _read_only(np.zeros((0, 4)), np.zeros((0, 0)))


@lru_cache(maxsize=16)
def weight_fit_arrays(hidden: int, seed: int, fall_angle: float,
                      catch_velocity: float) -> tuple[np.ndarray, np.ndarray]:
    """
    Return `neural.weight_fit` of the law's networks and fit region, as read-only arrays.

    Cached: every controller of a sweep shares them.
    """
    v_f, v_g = input_weights(hidden, seed)
    return _read_only(*weight_fit(v_f, v_g, fit_region(fall_angle, catch_velocity)))


@lru_cache(maxsize=16)
def nominal_weights(model: PlantParams, hidden: int, seed: int, fall_angle: float,
                    catch_velocity: float) -> tuple[np.ndarray, np.ndarray]:
    """
    Return W0 = (W_f0, W_g0) fitted to `model`, as read-only arrays.

    Cached: every controller of a sweep shares its nominal model.
    """
    return _read_only(*fitted_weights(
        model, *weight_fit_arrays(hidden, seed, fall_angle, catch_velocity)))


@njit
def reset_weights(w, w0, x, phi):
    w[:] = w0
    x[:] = 1.0
    phi[:] = 0.0


@njit
def weight_norm_pair(w, m):
    sq_f = 0.0
    sq_g = 0.0
    for j in range(m):
        sq_f += w[j] * w[j]
        sq_g += w[m + j] * w[m + j]
    return math.sqrt(sq_f), math.sqrt(sq_g)


@njit
def adaptive_law(x, v, w, w0, phi, m, k1, k2, k3, K_f, K_g, k_wf, k_wg, G_min, eta,
                 robust_width, u_max, q1, q2, dq1, dq2, q_d, dq_d, ddq_d, dt, adapt):
    """AdaptiveNeuralLaw.step: (u, y, e1, e2, F_hat, G_hat, u_raw, |W_f|, |W_g|)."""
    e1, e2, de1, de2 = error_kernel(q1, q2, dq1, dq2, q_d, dq_d)
    x[0], x[1], x[2] = wrap_angle(q2), dq1, dq2
    u, y, f_hat, g_hat, wf_norm, wg_norm, u_raw = adaptive_step(
        x, v, w, w0, phi, m, k1, k2, k3, K_f, K_g, k_wf, k_wg, G_min, eta, robust_width,
        u_max, e1, e2, de1, de2, ddq_d, dt, adapt)
    return u, y, e1, e2, f_hat, g_hat, u_raw, wf_norm, wg_norm


def make_law(params: ControllerParams):
    if params.law == 'adaptive':
        return AdaptiveNeuralLaw(params)
    return LqrLaw(params) if params.law == 'lqr' else ExactModelLaw()
