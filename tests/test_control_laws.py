# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Control laws against hand-derived facts: eq. (20), the Lyapunov function (32), Remark 2."""

import math

import numpy as np
import pytest

from rip_controller.errors import GainError
from rip_controller.gains import ControllerParams
from rip_controller.kernels import adaptive_step
from rip_controller.laws import AdaptiveNeuralLaw, ExactModelLaw
from rip_controller.neural import (f_features, fit_nominal_weights, fit_region, g_features,
                                   input_weights, network_inputs)
from rip_controller.tracking import (check_gain_condition, filtered_error, tracking_errors,
                                     wrap_angle)
from rip_core.jit import COMPILED
from rip_model.dynamics import accelerations, lumped_drift_and_gain
from rip_model.params import PlantParams

PAPER = PlantParams()


def test_wrap_angle():
    assert wrap_angle(2 * math.pi + 0.1) == pytest.approx(0.1)
    assert wrap_angle(-0.1) == pytest.approx(-0.1)
    assert wrap_angle(math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)


def test_filtered_error_eq17():
    e = tracking_errors((0.1, 2 * math.pi + 0.05, 0.3, -0.2), (0.5, 1.0, 0.0))
    assert (e.e1, e.e2, e.de1, e.de2) == pytest.approx((0.4, -0.05, 0.7, 0.2))
    assert filtered_error(1.0, 5.0, e) == pytest.approx(0.4 - 0.25 + 0.7 + 0.2)


@pytest.mark.parametrize('k1, k2', [(1.0, 5.0), (2.0, 25.0)])  # simulation and experiment
def test_condition_18_holds_for_the_papers_gains(k1, k2):
    check = check_gain_condition(PAPER, k1, k2)
    assert check.satisfied and not check.failures


def test_condition_18_reports_which_inequality_fails():
    k2_min = (PAPER.P4 + PAPER.P7) / PAPER.P3 + PAPER.P5 * (PAPER.P3 - PAPER.P4) / (
        PAPER.P3 * (PAPER.P5 - PAPER.P7))
    check = check_gain_condition(PAPER, 1.0, 1.0)
    assert not check.satisfied and check.k2_min == pytest.approx(k2_min)
    assert 'k2 >' in check.failures[0]
    assert check.k2_min == pytest.approx(1.038, abs=1e-3)
    assert 'k1 < P5/P7' in check_gain_condition(PAPER, 800.0, 5.0).failures[0]
    assert 'P3 > P4' in check_gain_condition(PAPER.with_values(P4=0.019, P1=0.2), 1.0, 5.0).failures[0]


def test_exact_law_gives_y_dot_equal_minus_k3_y():
    params = ControllerParams(law='exact', u_max=1e6)
    law = ExactModelLaw()
    rng = np.random.default_rng(3)
    for _ in range(20):
        state = (rng.uniform(-1, 1), rng.uniform(-0.4, 0.4), rng.uniform(-2, 2), rng.uniform(-2, 2))
        ref = tuple(rng.uniform(-1, 1, 3))
        out = law.step(params, state, ref, 1e-3)
        a1, a2 = accelerations(PAPER, state, out.torque)
        e = tracking_errors(state, ref)
        y_dot = params.k1 * e.de1 + params.k2 * e.de2 + ref[2] - a1 - a2     # eq. (19)
        assert y_dot == pytest.approx(-params.k3 * out.y, rel=1e-9, abs=1e-9)


def lyapunov_run(sign: float, steps: int = 4000, dt: float = 1e-4):
    """Scalar error dynamics y' = a(t) - F - G u with F, G exactly in the networks' span.

    Returns V of eq. (32) along the run, with K_f, K_g multiplied by `sign`.
    """
    m = 10
    v_f, v_g = input_weights(m, seed=4)
    rng = np.random.default_rng(5)
    w_true = np.concatenate([rng.normal(0, 3, m), -4.0 - rng.uniform(0, 1, m)])
    w = w_true + np.concatenate([rng.normal(0, 1.0, m), rng.normal(0, 0.2, m)])
    v = np.ascontiguousarray(np.hstack([v_f, v_g]))
    K_f, K_g, k1, k3 = -10.0 * sign, -2.5 * sign, 1.0, 18.0
    y = 1.0
    phi = np.zeros(2 * m)
    values = []
    for k in range(steps):
        t = k * dt
        state = np.array([0.3 * math.sin(t), 0.1 * math.cos(2 * t), 0.3 * math.cos(t),
                          -0.2 * math.sin(2 * t)])
        x = np.append(state[1:], 1.0)
        w_err = w_true - w
        values.append(0.5 * y * y + 0.5 * (w_err[:m] @ w_err[:m]) / abs(K_f)
                      + 0.5 * (w_err[m:] @ w_err[m:]) / abs(K_g))
        a = math.sin(3 * t)
        # e1 = y / k1 and no other error: the law sees exactly this y, with q_d'' = a
        u, y_seen, _, _, _, _, _ = adaptive_step(x, v, w, w.copy(), phi, m, k1, 5.0, k3, K_f,
                                                 K_g, 0.0, 0.0, 0.5, 0.0, 0.1, 1e9, y / k1,
                                                 0.0, 0.0, 0.0, a, dt, True)
        assert y_seen == pytest.approx(y)
        phi_x = np.concatenate([f_features(v_f, x), g_features(v_g, x)])
        f_true, g_true = w_true[:m] @ phi_x[:m], w_true[m:] @ phi_x[m:]
        y += dt * (a - f_true - g_true * u)
    return np.array(values)


def test_update_laws_decrease_the_lyapunov_function():
    v = lyapunov_run(+1.0)
    # V' = -k3 y^2 <= 0, up to the O(dt^2) error of the Euler steps
    assert np.all(np.diff(v) <= 1e-7)
    assert v[-1] < 0.5 * v[0]


def test_the_texts_sign_makes_the_lyapunov_function_grow():
    # W' = -K y phi with the paper's negative K: the weights run away within seconds
    v = lyapunov_run(-1.0, steps=40000)
    assert v[-1] > 10.0 * v[0]


def test_paper_gains_are_accepted_and_positive_learning_gains_rejected():
    ControllerParams(K_f=-10.0, K_g=-2.5, k_wf=0.1, k_wg=0.35)
    ControllerParams(k1=2.0, k2=25.0, k3=75.0, K_f=-0.85, K_g=-0.65, k_wf=0.45, k_wg=0.5)
    with pytest.raises(GainError, match='K_f must be < 0'):
        ControllerParams(K_f=10.0)


@pytest.mark.parametrize('changes, message', [
    ({'k3': -1.0}, 'k3 must be > 0'),
    ({'k2': 0.5}, 'condition \\(18\\)'),
    ({'k1': float('nan')}, 'k1 must be finite'),
    ({'k3': 'fast'}, 'k3 must be of type float'),
    ({'law': 'pid'}, 'law must be one of'),
    ({'fall_angle': 1.2}, 'arccos'),
    ({'nonsense': 1.0}, 'unknown controller parameter'),
])
def test_bad_gains_are_rejected_with_a_reason(changes, message):
    with pytest.raises(GainError, match=message):
        ControllerParams().with_values(**changes)


def test_model_parameters_change_through_dotted_names():
    params = ControllerParams().with_values(**{'model.P5': 0.6, 'k3': 20})
    assert params.model.P5 == 0.6 and params.k3 == 20.0
    assert params.flat()['model.P5'] == 0.6


def test_projection_keeps_G_hat_below_minus_G_min():
    params = ControllerParams(K_g=-500.0, k_wg=0.0, G_min=1.0)
    law = AdaptiveNeuralLaw(params)
    rng = np.random.default_rng(0)
    for _ in range(3000):
        state = tuple(rng.uniform([-1, -0.3, -3, -3], [1, 0.3, 3, 3]))
        out = law.step(params, state, (0.0, 0.0, 0.0), 1e-3)
        assert out.G_hat <= -1.0
        assert float(law.w_g @ law.phi_g) <= -1.0 + 1e-9


def test_nominal_initialisation_starts_near_the_true_G():
    params = ControllerParams()
    law = AdaptiveNeuralLaw(params)
    out = law.step(params, (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0)
    _, g_true = lumped_drift_and_gain(PAPER, (0.0, 0.0, 0.0, 0.0))
    assert out.G_hat == pytest.approx(g_true, rel=0.15)
    zero = AdaptiveNeuralLaw(ControllerParams(weight_init='zero'))
    assert zero.step(params.with_values(weight_init='zero'), (0, 0, 0, 0), (0, 0, 0), 0.0).G_hat == -1.0


def test_fit_reproduces_G_over_the_balance_region():
    v_f, v_g = input_weights(10, 1)
    _, w_g = fit_nominal_weights(PAPER, v_f, v_g, fit_region(0.7, 6.0))
    states = np.random.default_rng(2).uniform([-1, -0.3, -2, -2], [1, 0.3, 2, 2], (200, 4))
    g_fit = g_features(v_g, network_inputs(states)) @ w_g
    g_true = np.array([lumped_drift_and_gain(PAPER, tuple(s))[1] for s in states])
    assert np.sqrt(np.mean((g_fit - g_true) ** 2)) < 1.5


def test_the_linear_fit_map_is_the_ridge_solve_of_each_model():
    # W0 = fit_map^T [F; G] at the sample states must be the ridge least squares of the
    # features on that model's F and G, whatever the model
    from rip_controller.neural import FIT_RIDGE, fit_output_weights, weight_fit
    v_f, v_g = input_weights(10, 1)
    states, fit_map = weight_fit(v_f, v_g, fit_region(0.7, 6.0))
    x = network_inputs(states)
    for model in (PAPER, PlantParams(P1=0.0503, P3=0.0199, P4=0.0112, P5=0.583)):
        targets = np.array([lumped_drift_and_gain(model, tuple(s)) for s in states])
        w0 = np.zeros(20)
        fit_output_weights(w0, states, fit_map, *model.as_tuple())
        for k, phi in enumerate((f_features(v_f, x), g_features(v_g, x))):
            a = phi.T @ phi + FIT_RIDGE * len(phi) * np.eye(10)
            direct = np.linalg.solve(a, phi.T @ targets[:, k])
            np.testing.assert_allclose(w0[10 * k:10 * (k + 1)], direct, rtol=1e-8,
                                       atol=1e-8 * np.max(np.abs(direct)))


@pytest.mark.skipif(not COMPILED, reason='numba not installed')
def test_compiled_kernel_equals_the_interpreted_source():
    m = 10
    v = np.ascontiguousarray(np.hstack(input_weights(m, 1)))
    args = dict(m=m, k1=1.0, k2=5.0, k3=18.0, K_f=-10.0, K_g=-2.5, k_wf=0.1, k_wg=0.35,
                G_min=1.0, eta=5.0, robust_width=0.1, u_max=1.0, e1=0.1, e2=-0.05, de1=0.2,
                de2=0.3, qdd_ref=-0.4, dt=1e-3, adapt=True)
    x = np.array([0.05, -0.2, 0.3, 1.0])
    w1 = np.linspace(-3, 3, 2 * m)
    w2 = w1.copy()
    r1 = adaptive_step(x, v, w1, w1.copy(), np.zeros(2 * m), **args)
    r2 = adaptive_step.py_func(x, v, w2, w2.copy(), np.zeros(2 * m), **args)
    np.testing.assert_allclose(r1, r2, rtol=1e-12)
    np.testing.assert_allclose(w1, w2, rtol=1e-12)
