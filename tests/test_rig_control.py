# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Control on a real rig's terms: the sampled loop, delay, model error, torque limits, safety.

Each scenario regression is a case a new user tried on the earlier controller and saw fail
(100 Hz catch, one sample of delay, -20 % / +20 % model error, 0.6 N m, a square reference).
"""

import math

import numpy as np
import pytest

from rip_controller.closed_loop import run_closed_loop
from rip_controller.errors import GainError
from rip_controller.gains import ControllerParams
from rip_controller.laws import AdaptiveNeuralLaw, lqr_design
from rip_controller.lqr import discretize, solve_dare
from rip_controller.predictor import StatePredictor
from rip_controller.reference import ReferenceParams, evaluate as reference_at
from rip_controller.supervisor import BRAKE_RELEASE_HOLD, Controller, Mode
from rip_controller.swingup import SwingUp
from rip_controller.tracking import wrap_angle
from rip_model.integrate import rk4_step
from rip_model.params import PlantParams
from rip_studies.metrics import run_metrics
from rip_studies.scenarios import SCENARIOS, apply_overrides, evaluate

REF = (0.0, 0.0, 0.0)
UPRIGHT = (0.0, 0.05, 0.0, 0.0)


# -- the discrete LQR ----------------------------------------------------------------------
def test_zoh_discretisation_of_a_double_integrator_is_exact():
    a, b = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])
    a_d, b_d = discretize(a, b, 0.01)
    np.testing.assert_allclose(a_d, [[1.0, 0.01], [0.0, 1.0]], atol=1e-14)
    np.testing.assert_allclose(b_d, [[0.5e-4], [0.01]], atol=1e-14)


@pytest.mark.parametrize('rate', [100.0, 250.0, 1000.0])
def test_lqr_solves_the_riccati_equation_and_stabilises_the_sampled_loop(rate):
    d = lqr_design(ControllerParams(control_rate=rate))
    assert np.all(np.abs(d.closed_loop_poles) < 1.0)
    # the closed-loop cost per second does not depend on the rate (value() is T x'Px)
    ref = lqr_design(ControllerParams(control_rate=1000.0))
    x = (0.0, 0.05, 0.2, -0.3)
    assert d.value(x) == pytest.approx(ref.value(x), rel=0.1)


def test_dare_fixed_point():
    a = np.array([[1.1, 0.1], [0.0, 0.95]])
    b = np.array([[0.0], [0.1]])
    q, r = np.eye(2), np.array([[0.5]])
    p = solve_dare(a, b, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    np.testing.assert_allclose(q + a.T @ p @ (a - b @ k), p, rtol=1e-8)


# -- the predictor -----------------------------------------------------------------------
def test_predictor_recovers_the_delayed_state_on_the_nominal_model():
    model, period, delay = PlantParams(), 0.01, 2
    predictor = StatePredictor(delay)
    x = (0.1, 0.2, -0.5, 1.0)
    torques = (0.3, -0.2)
    truth = x
    for u in torques:
        predictor.record(u)
        for _ in range(5):
            truth = rk4_step(model, truth, u, 0.0, period / 5)
    np.testing.assert_allclose(predictor.predict(model, x, period), truth, atol=1e-12)
    assert StatePredictor(0).predict(model, x, period) == x


# -- gains checked against the sample period ---------------------------------------------
def test_gains_are_checked_against_the_sample_period():
    ControllerParams(control_rate=100.0, k1=2.0, k2=25.0, k3=75.0, K_f=-0.85, K_g=-0.65,
                     k_wf=0.45, k_wg=0.5)                      # the paper's rig gains, 100 Hz
    with pytest.raises(GainError, match='k3 T = 1.2'):
        ControllerParams(control_rate=100.0, k3=120.0)
    with pytest.raises(GainError, match='leakage factor'):
        ControllerParams(control_rate=100.0, K_f=-100.0, k_wf=1.0)


# -- adaptation without windup -------------------------------------------------------------
def test_weights_hold_while_the_torque_saturates_or_is_not_applied():
    params = ControllerParams(u_max=0.05)
    law = AdaptiveNeuralLaw(params)
    w = law._w.copy()
    out = law.step(params, (0.0, 0.2, 0.0, 1.0), REF, 1e-3)
    assert abs(out.raw_torque) > params.u_max and abs(out.torque) == params.u_max
    np.testing.assert_array_equal(law._w, w)
    params = ControllerParams()
    law.step(params, (0.0, 0.01, 0.0, 0.0), REF, 1e-3, adapt=False)
    np.testing.assert_array_equal(law._w, w)
    law.step(params, (0.0, 0.01, 0.0, 0.0), REF, 1e-3)
    assert not np.array_equal(law._w, w)


def _balancing(params=None):
    c = Controller(params or ControllerParams(lqr_catch=False))
    c.step(0.0, UPRIGHT, REF, 1e-3)
    assert c.mode is Mode.BALANCE
    return c


def test_actuator_mismatch_pauses_the_adaptation():
    c = _balancing()
    c.step(0.001, UPRIGHT, REF, 1e-3, applied_torque=None)
    w = c.law._w.copy()
    c.step(0.002, UPRIGHT, REF, 1e-3, applied_torque=0.9)    # not what was sent
    np.testing.assert_array_equal(c.law._w, w)


def test_a_stall_does_not_kick_the_torque():
    c, d = _balancing(), _balancing()
    state = (0.0, 0.01, 0.0, 0.02)
    for k in range(1, 50):
        c.step(k * 1e-3, state, REF, 1e-3)
        d.step(k * 1e-3, state, REF, 1e-3)
    normal = d.step(0.051, state, REF, 2e-3)
    stalled = c.step(0.55, state, REF, 0.5)     # 0.5 s gap in the clock
    assert stalled.torque == pytest.approx(normal.torque, abs=1e-9)
    assert abs(stalled.torque) < 0.5 * c.params.u_max


# -- supervisor and safety -----------------------------------------------------------------
def test_an_external_fault_is_safe_at_once_and_needs_a_reset():
    c = _balancing()
    out = c.fault(0.01, 'driver fault: arm beyond soft limit')
    assert c.mode is Mode.SAFE and 'driver fault' in out[0].reason
    assert c.step(0.02, UPRIGHT, REF, 1e-3).torque == 0.0
    assert c.step(0.03, UPRIGHT, REF, 1e-3).mode is Mode.SAFE
    c.reset(0.04)
    assert c.step(0.05, UPRIGHT, REF, 1e-3).mode is Mode.BALANCE


def test_safe_brakes_the_arm_to_rest_before_releasing_the_torque():
    c = _balancing()
    out = c.step(0.01, (2.6, 0.05, 1.5, 0.0), REF, 1e-3)
    assert out.mode is Mode.SAFE and 'arm_limit' in out.transitions[0].reason
    assert out.torque == pytest.approx(-c.params.swing_u_max)    # -brake_gain q1', clipped
    assert c.step(0.02, (2.7, 0.05, 0.5, 0.0), REF, 1e-3).torque == pytest.approx(-0.5)
    # slow for a moment (a swinging pendulum swings the arm's speed through zero): braking on
    assert c.step(0.03, (2.7, 0.05, 0.01, 0.0), REF, 1e-3).torque == pytest.approx(-0.01)
    assert c.step(0.04, (2.7, 0.05, 0.3, 0.0), REF, 1e-3).torque == pytest.approx(-0.3)
    # slow for BRAKE_RELEASE_HOLD: released, for good
    t = 0.05
    while t < 0.05 + BRAKE_RELEASE_HOLD:
        assert c.step(t, (2.7, 0.05, 0.01, 0.0), REF, 1e-3).torque == pytest.approx(-0.01)
        t += 0.01
    assert c.step(t + 0.01, (2.7, 0.05, 0.01, 0.0), REF, 1e-3).torque == 0.0
    assert c.step(t + 0.02, (2.7, 0.05, 0.5, 0.0), REF, 1e-3).torque == 0.0


# draw 0 of `rip scenario sweep --spread 0.3 --seed 2024`: weak coupling, strong gravity
WEAK_PLANT = {'P1': 0.0684, 'P2': 0.0123, 'P3': 0.0164, 'P4': 0.0155, 'P5': 0.659, 'P6': 0.0065,
              'P7': 0.00052}


@pytest.mark.parametrize('plant', [{}, WEAK_PLANT], ids=['paper', 'weak-coupling'])
@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_an_arm_limit_with_the_pendulum_swinging_ends_with_the_arm_at_rest(plant, rate):
    # the brake must not let go while the pendulum still swings. An arm limit of 1 rad is
    # crossed for certain by the swing-up's first pumps (the arm passes 1.6-1.9 rad), with the
    # pendulum swinging at 1.7-8 rad/s: SAFE then, not by which side a lost balance lands on
    scenario = SCENARIOS['swing-up']
    setup = apply_overrides(scenario.setup, dict(plant, sample_rate=rate, delay_samples=1,
                                                 velocity_cutoff_hz=0.0, frequency=0.5,
                                                 arm_limit=1.0))
    run = run_closed_loop(setup)
    safe = next((tr.time for tr in run.transitions if tr.target is Mode.SAFE), None)
    assert safe is not None, run.transitions
    k = min(int(np.searchsorted(run.series['time'], safe)), len(run.series['time']) - 1)
    assert abs(run.series['dq2'][k]) > 1.0, 'the pendulum should swing when SAFE brakes'
    assert np.max(np.abs(run.series['q1'])) < 2.5
    assert abs(run.series['dq1'][-1]) < 0.1


def test_safe_after_max_falls():
    c = Controller(ControllerParams(max_falls=2, lqr_catch=False))
    t = 0.0
    for fall in range(2):
        c.step(t, UPRIGHT, REF, 1e-3)
        out = c.step(t + 0.001, (0.0, 0.9, 0.0, 0.0), REF, 1e-3)
        t += 1.0
    assert out.mode is Mode.SAFE and 'fall 2 of max_falls 2' in out.transitions[-1].reason


def test_catch_test_looks_at_the_whole_state():
    c = Controller()
    c.step(0.0, (0.0, math.pi, 0.0, 0.0), REF, 1e-3)
    # inside the angle window, but the arm races at 8 rad/s: the LQR rollout cannot hold it
    assert c.step(0.001, (0.0, 0.3, 8.0, 3.0), REF, 1e-3).mode is Mode.SWING_UP
    assert c.step(0.002, (0.0, 0.1, 0.0, 0.5), REF, 1e-3).mode is Mode.BALANCE


def test_default_arm_limit_sits_inside_the_drivers_soft_limit():
    from rip_driver.safety import SafetyLimits
    assert ControllerParams().arm_limit < SafetyLimits().arm_soft_limit


# -- swing-up robust to the energy scale ------------------------------------------------------
def _swing_from_hanging(plant, params, seconds=6.0):
    """Swing-up alone on `plant`; the first time the pendulum enters the catch window."""
    swing = SwingUp(params)
    x = (0.0, math.pi - 0.01, 0.0, 0.0)
    for k in range(round(seconds / 1e-3)):
        x = rk4_step(plant, x, swing.torque(params, x), 0.0, 1e-3)
        if abs(wrap_angle(x[1])) < params.catch_angle and abs(x[3]) < params.catch_velocity:
            return k * 1e-3
    return None


def test_apex_correction_reaches_the_top_where_the_nominal_energy_scale_does_not():
    # true gravity torque +30 %, pendulum inertia -20 %: the nominal energy is off by far
    plant = PlantParams().with_values(P5=0.5076 * 1.3, P4=0.0131 * 0.8)
    assert _swing_from_hanging(plant, ControllerParams(swing_apex_gain=0.0)) is None
    reached = _swing_from_hanging(plant, ControllerParams())
    assert reached is not None and reached < 5.0


# draw 32 of `rip scenario sweep --spread 0.2 --seed 11`: P1 P4 only 11 % above P3^2. Holding
# the arm still against the pendulum's reaction needs more than 1 N m here; the energy of the
# pendulum on a free arm is what the swing-up pumps (tests: it stalled 100 degrees short of
# upright for 40 s when it pumped the energy of the pendulum on a held arm).
NEAR_SINGULAR = {'P1': 0.050075, 'P2': 0.016143, 'P3': 0.022189, 'P4': 0.010950, 'P5': 0.56187,
                 'P6': 0.006726, 'P7': 0.000727}


@pytest.mark.parametrize('rate', [100.0, 250.0, 1000.0])
def test_a_near_singular_plant_swings_up_and_balances_with_the_nominal_model(rate):
    plant = PlantParams(**NEAR_SINGULAR)
    assert plant.P1 * plant.P4 < 1.12 * plant.P3 ** 2
    scenario = SCENARIOS['swing-up']
    setup = apply_overrides(scenario.setup, dict(
        NEAR_SINGULAR, sample_rate=rate, velocity_cutoff_hz=30.0 if rate >= 250 else 0.0,
        frequency=0.5))
    run = run_closed_loop(setup)
    metrics = run_metrics(run.series, scenario.score_from, setup.controller.u_max)
    assert metrics.balanced and metrics.swing_up_time_s < 5.0, run.transitions
    assert np.max(np.abs(run.series['q1'])) < ControllerParams().arm_limit


def test_a_running_arm_goes_safe_while_it_can_still_stop_inside_the_limit():
    c = Controller(ControllerParams(lqr_catch=False))
    assert c.step(0.0, UPRIGHT, REF, 1e-3).mode is Mode.BALANCE
    # 1.8 rad at 3 rad/s: the full brake (g1 = 28 rad/s^2 per N m) stops it at 1.96 rad
    assert c.step(0.001, (1.8, 0.05, 3.0, 0.0), REF, 1e-3).mode is Mode.BALANCE
    # at 7 rad/s it would stop at 2.68 rad, beyond the 2.5 rad arm_limit: SAFE, brake on
    out = c.step(0.002, (1.8, 0.05, 7.0, 0.0), REF, 1e-3)
    assert out.mode is Mode.SAFE and out.torque == pytest.approx(-1.0)
    assert 'would stop at 2.6' in out.transitions[-1].reason


# -- reference shaping ---------------------------------------------------------------------
def test_square_edges_respect_the_acceleration_bound():
    p = ReferenceParams(type='square', amplitude=0.5, frequency=0.5, max_acceleration=4.0)
    acc = [abs(reference_at(p, t)[2]) for t in np.arange(0.0, 20.0, 1e-3)]
    assert max(acc) <= 4.0 + 1e-9
    assert p.edge_time == pytest.approx(math.sqrt(10.0 / math.sqrt(3.0) * 1.0 / 4.0))


# -- the regressions a new user found ----------------------------------------------------------
@pytest.mark.parametrize('name, overrides', [
    ('swing-up', {'sample_rate': 100.0, 'velocity_cutoff_hz': 0.0}),
    ('swing-up', {'sample_rate': 100.0, 'delay_samples': 1, 'velocity_cutoff_hz': 0.0}),
    ('swing-up', {'sample_rate': 250.0, 'delay_samples': 1}),
    ('paper-case1', {'P3': 0.0148, 'P5': 0.609}),
    ('swing-up', {'P5': 0.609}),
    ('swing-up', {'u_max': 0.6, 'swing_u_max': 0.6}),
    ('rig-100hz', {'type': 'square', 'amplitude': 0.3, 'frequency': 2 * math.pi / 10}),
])
def test_rig_conditions_that_used_to_fail(name, overrides):
    scenario = SCENARIOS[name]
    result = evaluate(scenario, apply_overrides(scenario.setup, overrides))
    assert result['balanced'], result['transitions']
    if name == 'swing-up':
        assert result['swing_up_time_s'] <= (15.0 if overrides.get('u_max', 1.0) < 1 else 5.0)


def test_rig_100hz_tracks_within_the_floor():
    result = evaluate(SCENARIOS['rig-100hz'], SCENARIOS['rig-100hz'].setup)
    assert result['balanced'] and result['rms_e1_rad'] <= 0.04


def test_initial_weights_cover_the_region_the_supervisor_allows():
    from rip_controller.neural import (fit_nominal_weights, fit_region, g_features,
                                       input_weights, network_inputs)
    from rip_model.dynamics import lumped_drift_and_gain
    model = PlantParams()
    v_f, v_g = input_weights(10, 1)
    rng = np.random.default_rng(4)   # anywhere balance may act: |q2| < 0.7, |q2'| < 6
    states = rng.uniform([-2, -0.7, -6, -6], [2, 0.7, 6, 6], (400, 4))
    truth = np.array([lumped_drift_and_gain(model, tuple(x))[1] for x in states])

    def rms_error(region):
        _, w_g = fit_nominal_weights(model, v_f, v_g, region)
        return float(np.sqrt(np.mean((g_features(v_g, network_inputs(states)) @ w_g - truth) ** 2)))

    # the earlier fit box (|q2| < 0.35, velocities < 4) against the supervisor's region
    narrow = ((0.0, 0.0), (-0.35, 0.35), (-4.0, 4.0), (-4.0, 4.0))
    assert rms_error(fit_region(0.7, 6.0)) < 0.9 * rms_error(narrow)
    # the arm angle is no input: the same state elsewhere on the circle gives the same F, G
    params = ControllerParams()
    law = AdaptiveNeuralLaw(params)
    a = law.step(params, (0.0, 0.2, 1.0, -1.0), REF, 0.0)
    b = law.step(params, (2.0, 0.2, 1.0, -1.0), (2.0, 0.0, 0.0), 0.0)
    assert (a.F_hat, a.G_hat) == (b.F_hat, b.G_hat)


def test_a_live_change_of_the_supervisor_thresholds_keeps_the_learnt_weights():
    c = _balancing()
    for k in range(1, 20):
        c.step(k * 1e-3, (0.0, 0.02, 0.1, 0.1), REF, 1e-3)
    w = c.law._w.copy()
    c.set_params(c.params.with_values(fall_angle=0.6, catch_velocity=5.0))
    np.testing.assert_array_equal(c.law._w, w)


def test_the_lqr_takes_back_over_when_the_balance_law_loses_the_pendulum():
    # the same plant: with the hand-back (default) it stays balanced, with no fall; the
    # hand-back is a transition with its reason
    scenario = SCENARIOS['swing-up']
    overrides = dict(WEAK_PLANT, sample_rate=100.0, delay_samples=1, velocity_cutoff_hz=0.0,
                     frequency=0.5, handback_memory=0.0)
    result = evaluate(scenario, apply_overrides(scenario.setup, overrides))
    assert result['balanced'], result['transitions']
    # how often the law hands back is a marginal count; that it does, and only that, is not
    modes = [t['to'] for t in result['transitions']]
    assert modes[:2] == ['SWING_UP', 'BALANCE'] and len(modes) > 2
    assert set(modes[2:]) == {'BALANCE'}
    assert all(t['reason'].startswith('handed back to the LQR')
               for t in result['transitions'][2:])
    assert result['rms_e1_rad'] < 0.1
    # the LQR hands over again after a hand-back, max_handbacks times, then keeps it (for
    # good with handback_memory 0; the memory: test_hand_backs_older_than_the_memory_...)
    limit = scenario.setup.controller.max_handbacks
    counted = [t['reason'].endswith(f'(hand-back {i} of max_handbacks {limit})')
               for i, t in enumerate(result['transitions'][2:], 1)]
    assert all(counted) and len(counted) <= limit + 1, result['transitions']
    once = evaluate(scenario, apply_overrides(scenario.setup, {**overrides, 'max_handbacks': 0}))
    assert [t['to'] for t in once['transitions']] == ['SWING_UP', 'BALANCE', 'BALANCE']


# draw 75 of the 100 Hz robustness study (seed 2024, spread 0.2): P1 P4 close to P3^2, so G at
# upright is about five times the nominal one
COUPLED_PLANT = {'P1': 0.0503, 'P2': 0.0127, 'P3': 0.0199, 'P4': 0.0112, 'P5': 0.583,
                 'P6': 0.0070, 'P7': 0.00064}


def _upright_gain(plant: dict | None = None) -> float:
    from rip_model.dynamics import lumped_drift_and_gain
    return lumped_drift_and_gain(PlantParams(**(plant or {})), (0.0, 0.0, 0.0, 0.0))[1]


def test_a_catch_fits_the_initial_weights_to_the_model_with_the_larger_G():
    # at 100 Hz with one sample of delay, W0 fitted to the nominal model leaves G_hat five
    # times too small on the coupled plant: the law's loop gain is five times too high, it
    # oscillates and is handed back. Fitted at the catch to the online model, which has
    # learnt the larger |G| in the swing-up, the law keeps the pendulum. The weak plant's
    # |G| is below the nominal one's: its W0 stays fitted to the nominal model.
    scenario = SCENARIOS['swing-up']
    loop = dict(sample_rate=100.0, delay_samples=1, velocity_cutoff_hz=0.0, frequency=0.5,
                counts_per_rev=4000)
    nominal, coupled = _upright_gain(), _upright_gain(COUPLED_PLANT)
    assert coupled < 4.0 * nominal < 0.0
    runs = {init: run_closed_loop(apply_overrides(
        scenario.setup, {**loop, **COUPLED_PLANT, 'weight_init': init}))
        for init in ('online', 'nominal')}
    caught = [tr.reason for tr in runs['online'].transitions if tr.reason.startswith('caught')]
    fitted = float(caught[0].split('W0 fitted to G ')[1])
    assert 2.0 * abs(nominal) < abs(fitted) <= 1.1 * abs(coupled), caught[0]
    for init, expected in (('online', fitted), ('nominal', nominal)):
        g_hat = runs[init].series['G_hat']
        first = np.flatnonzero(np.isfinite(g_hat))[0]   # the blend's first step: W = W0
        assert g_hat[first] == pytest.approx(expected, rel=0.3), init
    assert not any('W0 fitted' in tr.reason for tr in runs['nominal'].transitions)
    handed_back = [tr for tr in runs['online'].transitions if tr.reason.startswith('handed')]
    assert not handed_back, handed_back
    weak = run_closed_loop(apply_overrides(scenario.setup, {**loop, **WEAK_PLANT}))
    reason = next(tr.reason for tr in weak.transitions if tr.reason.startswith('caught'))
    assert abs(_upright_gain(WEAK_PLANT)) < abs(nominal)
    assert reason.endswith(f'W0 fitted to G {nominal:.3g}'), reason


POSITIVE_G = {'P1': 0.02, 'P3': 0.0125, 'P4': 0.0185}   # P4 > P3: G = +28 at upright


def test_the_refit_takes_the_estimate_only_with_the_larger_negative_G_and_reset_forgets_it():
    # the catch step fits W0 to the online model's estimate as it stands: set it by hand
    # (and accept any catch: the rollout on a plant with G > 0 would refuse it)
    nominal = _upright_gain()
    cases = ((COUPLED_PLANT, _upright_gain(COUPLED_PLANT)),       # |G| 5x: taken
             (WEAK_PLANT, nominal),                                # |G| smaller: nominal
             (POSITIVE_G, nominal))                                # G > 0: nominal
    assert _upright_gain(POSITIVE_G) > abs(nominal)
    for plant, expected in cases:
        c = Controller(ControllerParams(lqr_catch=False, catch_level=1e6))
        initial = c.law._w0.copy()
        c.online_model.p_hat[:7] = PlantParams(**plant).as_tuple()
        c.step(0.0, UPRIGHT, REF, 1e-3)
        assert c.mode is Mode.BALANCE
        assert c.transitions[-1].reason.endswith(f'W0 fitted to G {expected:.3g}'), plant
        assert np.array_equal(c.law._w0, initial) == (expected == nominal)
        c.reset(0.01)
        np.testing.assert_array_equal(c.law._w0, initial)
        np.testing.assert_array_equal(c.law._w, initial)


def test_hand_backs_older_than_the_memory_are_forgotten():
    # the plant whose law keeps losing the pendulum: after max_handbacks + 1 hand-backs the
    # LQR keeps it, for good with handback_memory 0, else until that long has passed since
    # the last hand-back; then it hands over again. The law's F_hat is NaN while the LQR
    # alone balances and finite from the hand-over's blend on.
    scenario = SCENARIOS['swing-up']
    limit = scenario.setup.controller.max_handbacks
    overrides = dict(WEAK_PLANT, sample_rate=100.0, delay_samples=1, velocity_cutoff_hz=0.0,
                     frequency=0.5)
    for memory in (0.0, 10.0):
        run = run_closed_loop(apply_overrides(scenario.setup,
                                              {**overrides, 'handback_memory': memory}))
        # the hand-back at which the LQR keeps it; how many come after the hand-over again is
        # a marginal count (docs/reference/testing.md), not asserted
        backs = [tr.time for tr in run.transitions if tr.reason.startswith('handed back')]
        kept = next((tr.time for tr in run.transitions
                     if f'(hand-back {limit + 1} of' in tr.reason), None)
        assert kept is not None, run.transitions
        t, law = run.series['time'], np.isfinite(run.series['F_hat'])
        after = t > kept + 0.05
        if memory == 0.0:
            assert backs[-1] == kept and not law[after].any()
        else:
            back_on = t[after & law][0]
            assert kept + memory <= back_on < kept + memory + 0.05
            assert not law[after & (t < kept + memory)].any()
