"""Balance/tracking laws: the exact-model law (20), the adaptive neural law (31) and LQR.

Both compute the arm torque u [N m] from the measured state, the arm reference and the
filtered error y of eq. (17), using

    y' = k1 e1' + k2 e2' + q_d1'' - F - G u                               (19)

Exact law (20):    u = (k1 e1' + k2 e2' + q_d1'' - F + k3 y) / G
                   gives y' = -k3 y on the true model.
Adaptive law (31): u = (k1 e1' + k2 e2' + q_d1'' - F_hat + k3 y + u_s) / G_hat
                   with F_hat, G_hat from the networks of `neural`, the update laws of
                   `gains` (signs per DESIGN.md), G_hat <= -G_min by projection (Remark 2)
                   and the bounded robust term u_s = eta tanh(y / robust_width).

The weights are integrated with forward Euler over the control period; they move only in
periods where the law's own torque was applied (kernels: saturation-aware adaptation).

LQR (`law: lqr`): the discrete LQR of rip_controller.lqr on the error state, the baseline
that needs neither F nor G, only the nominal linear model at upright.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rip_controller.gains import ControllerParams
from rip_controller.kernels import adaptive_step
from rip_controller import lqr
from rip_controller.neural import fit_nominal_weights, fit_region, input_weights
from rip_controller.tracking import filtered_error, tracking_errors, wrap_angle
from rip_sim.dynamics import lumped_drift_and_gain


@dataclass
class LawOutput:
    torque: float    # N m, saturated to u_max
    y: float         # rad/s
    e1: float        # rad
    e2: float        # rad
    F_hat: float     # rad/s^2 (the nominal F for the exact law, NaN for LQR)
    G_hat: float     # rad/(s^2 N m) (the nominal G for the exact law, NaN for LQR)
    raw_torque: float = math.nan   # N m, before saturation


def _saturate(u: float, limit: float) -> float:
    """Clamp to +-limit; a non-finite value passes through for the supervisor to catch."""
    return max(-limit, min(limit, u)) if math.isfinite(u) else u


class ExactModelLaw:
    """Eq. (20) on the nominal model: the baseline that knows F and G."""

    weight_norms = (0.0, 0.0)

    def reset(self, params: ControllerParams) -> None:
        pass

    def step(self, params: ControllerParams, state, reference, dt: float,
             adapt: bool = True) -> LawOutput:
        e = tracking_errors(state, reference)
        y = filtered_error(params.k1, params.k2, e)
        q = (state[0], wrap_angle(state[1]), state[2], state[3])
        f, g = lumped_drift_and_gain(params.model, q)
        u = (params.k1 * e.de1 + params.k2 * e.de2 + reference[2] - f + params.k3 * y) / g
        return LawOutput(_saturate(u, params.u_max), y, e.e1, e.e2, f, g, u)


def lqr_design(params: ControllerParams) -> lqr.LqrDesign:
    """The LQR of `params` (nominal model, control period, weights)."""
    return lqr.design(params.model, 1.0 / params.control_rate,
                      (params.lqr_q_arm, params.lqr_q_pendulum, params.lqr_q_arm_velocity,
                       params.lqr_q_pendulum_velocity), params.lqr_r)


def lqr_error(params: ControllerParams, state, reference) -> tuple[float, float, float, float]:
    """LQR error state (q1 - q_d, q2, q1' - q_d', q2'); the arm part is clipped to
    +-lqr_arm_error_max so that an arm far from its reference cannot saturate the catch."""
    limit = params.lqr_arm_error_max
    return (max(-limit, min(limit, state[0] - reference[0])), wrap_angle(state[1]),
            state[2] - reference[1], state[3])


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
        e = tracking_errors(state, reference)
        err = lqr_error(params, state, reference)
        k = self.design.gain
        u = self.design.arm_feedforward * reference[2] - float(
            k[0] * err[0] + k[1] * err[1] + k[2] * err[2] + k[3] * err[3])
        y = filtered_error(params.k1, params.k2, e)
        return LawOutput(_saturate(u, params.u_max), y, e.e1, e.e2, math.nan, math.nan, u)


class AdaptiveNeuralLaw:
    """Eq. (31) with the two adaptive networks; `reset` re-initialises the weights to W0.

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
            if params.weight_init == 'nominal':
                region = fit_region(params.fall_angle, params.catch_velocity)
                w_f0, w_g0 = fit_nominal_weights(params.model, v_f, v_g, region)
            else:
                w_f0, w_g0 = np.zeros(m), np.zeros(m)
            self.v_f, self.v_g = v_f, v_g
            self._v = np.ascontiguousarray(np.hstack([v_f, v_g]))
            self._w0 = np.concatenate([w_f0, w_g0])
            self._m = m
            self._structure = structure
        self._w = self._w0.copy()
        self._x = np.ones(len(self._v))
        self._phi = np.zeros(2 * self._m)
        self.weight_norms = (float(np.linalg.norm(self.w_f)), float(np.linalg.norm(self.w_g)))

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
        """`adapt` false holds the weights this period (the caller knows the torque will
        not be applied as computed)."""
        e = tracking_errors(state, reference)
        x = self._x
        x[0], x[1], x[2] = wrap_angle(state[1]), state[2], state[3]
        p = params
        u, y, f_hat, g_hat, norm_f, norm_g, u_raw = adaptive_step(
            x, self._v, self._w, self._w0, self._phi, self._m, p.k1, p.k2, p.k3, p.K_f, p.K_g,
            p.k_wf, p.k_wg, p.G_min, p.eta, p.robust_width, p.u_max,
            e.e1, e.e2, e.de1, e.de2, float(reference[2]), dt, adapt)
        if math.isfinite(u):
            self.weight_norms = (norm_f, norm_g)
        return LawOutput(u, y, e.e1, e.e2, f_hat, g_hat, u_raw)


def make_law(params: ControllerParams):
    if params.law == 'adaptive':
        return AdaptiveNeuralLaw(params)
    return LqrLaw(params) if params.law == 'lqr' else ExactModelLaw()


def warm_up(params: ControllerParams) -> None:
    """Run one throwaway step of each compiled kernel (the adaptive step, the catch rollout)
    so that they are loaded (or compiled, on a fresh install) before the first real sample
    instead of stalling it by seconds."""
    AdaptiveNeuralLaw(params).step(params, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    LqrLaw(params).design.rollout(params.model, (0.0, 0.0, 0.0, 0.0), arm_error_max=1.0,
                                  u_max=params.u_max, horizon=params.period,
                                  fall_angle=params.fall_angle)
