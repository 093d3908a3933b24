# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The controller's online plant model (rip_controller.online_model) and what it is for: a
swing-up and a catch that hold on plants the nominal model describes badly."""

import math

import numpy as np
import pytest

from rip_controller.online_model import OnlineModel, triangle_weights
from rip_model.integrate import rk4_step
from rip_model.params import PlantParams
from rip_model.regressor import NAMES
from rip_studies.scenarios import SCENARIOS, apply_overrides, evaluate

NOMINAL = PlantParams()


@pytest.mark.parametrize('h', [1, 2, 4, 40])
def test_triangle_weights_make_the_second_difference_exact(h):
    # a piecewise-constant acceleration a_j over 2h unit periods: the second difference of
    # the position about the middle is the triangle-weighted mean of the a_j (times h^2)
    w = triangle_weights(h)
    assert w.sum() == pytest.approx(1.0) and np.allclose(w, w[::-1])
    accel = np.random.default_rng(h).normal(size=2 * h)
    position, velocity, positions = 0.0, 0.3, [0.0]
    for a in accel:
        position += velocity + 0.5 * a
        velocity += a
        positions.append(position)
    second = positions[-1] - 2.0 * positions[h] + positions[0]
    assert second == pytest.approx(h * h * float(w @ accel), rel=1e-12, abs=1e-12)


def _excite(plant, estimator, period, seconds, delay=0, seed=0):
    """Random steps of torque on `plant` from a swing of 0.5 rad, angles to `estimator`
    `delay` samples late, as the controller would feed it."""
    rng = np.random.default_rng(seed)
    x = (0.0, math.pi - 0.5, 0.0, 0.0)
    history = []
    u = 0.0
    substeps = max(1, round(period / 1e-3))
    for k in range(round(seconds / period)):
        history.append((x[0], x[1]))
        seen = history[-1 - delay] if len(history) > delay else history[0]
        estimator.observe(*seen)
        if k % max(1, round(0.05 / period)) == 0:
            u = float(rng.uniform(-0.5, 0.5))
        estimator.record(u)
        for _ in range(substeps):
            x = rk4_step(plant, x, u, 0.0, period / substeps)
    return estimator


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_the_estimate_moves_from_a_wrong_prior_to_the_plant(rate):
    plant = NOMINAL.with_values(P1=0.0619 * 0.8, P3=0.0185 * 1.2, P5=0.5076 * 1.25)
    est = _excite(plant, OnlineModel(NOMINAL, 1.0 / rate, 0, 0.3), 1.0 / rate, 4.0).estimate
    for name in ('P1', 'P3', 'P4', 'P5'):
        assert getattr(est, name) == pytest.approx(getattr(plant, name), rel=0.04), name
    # with no rows it is the nominal model
    assert OnlineModel(NOMINAL, 0.01, 0, 0.3).estimate == NOMINAL


def test_the_estimator_accounts_for_the_delay_of_the_angles():
    plant = NOMINAL.with_values(P1=0.0619 * 0.8, P3=0.0185 * 1.2)
    right = _excite(plant, OnlineModel(NOMINAL, 0.01, 2, 0.3), 0.01, 4.0, delay=2).estimate
    wrong = _excite(plant, OnlineModel(NOMINAL, 0.01, 0, 0.3), 0.01, 4.0, delay=2).estimate
    error = lambda est: max(abs(getattr(est, n) / getattr(plant, n) - 1.0)
                            for n in ('P1', 'P3', 'P4', 'P5'))
    assert error(right) < 0.04 < error(wrong)


def test_gaps_and_foreign_torques_add_no_rows_and_a_non_finite_angle_is_a_gap():
    om = OnlineModel(NOMINAL, 0.01, 0, 0.3)
    for k in range(20):
        om.observe(0.01 * k, math.pi)
        om.record(0.1, applied=False)      # the plant did not apply what was sent
    assert om.rows == 0
    om.observe(math.nan, math.pi)
    om.record(0.1)
    _excite(NOMINAL, om, 0.01, 1.0)
    assert om.rows > 0 and all(math.isfinite(getattr(om.estimate, n)) for n in NAMES)


def test_the_estimate_keeps_the_mass_matrix_positive_definite():
    # a plant at the edge (P1 P4 = 1.02 P3^2): the estimate may come close, never past it
    plant = NOMINAL.with_values(P3=math.sqrt(0.0619 * 0.0131 / 1.02))
    est = _excite(plant, OnlineModel(NOMINAL, 0.01, 0, 0.3), 0.01, 4.0).estimate
    assert est.P1 * est.P4 >= 1.01 * est.P3 ** 2 * (1.0 - 1e-9)


# Weak-coupling plants of the robustness sweep (`rip scenario sweep --seed 2024 --spread 0.2`,
# draws 25 and 36, P3 low and P4 high) on which the nominal model often fails at 100 Hz: its
# catch rollout overstates the arm's authority, the pendulum falls after the catch and the
# next swing-up runs the arm into its limit. Whether it fails on one plant is a marginal
# outcome (a 0.5 % change of the P flips it about half the time), so the statement is over
# each draw's neighbourhood: the draw and NEIGHBOURS - 1 plants within +-0.5 % of it.
WEAK_A = {'P1': 1.051, 'P2': 0.914, 'P3': 0.854, 'P4': 1.166, 'P5': 0.992, 'P6': 0.949,
          'P7': 1.084}
WEAK_B = {'P1': 1.14, 'P2': 1.13, 'P3': 0.89, 'P4': 1.18, 'P5': 0.81, 'P6': 1.04, 'P7': 1.07}
NEIGHBOURS = 4


def neighbourhood(factors: dict[str, float], seed: int) -> list[dict[str, float]]:
    """The draw's P and NEIGHBOURS - 1 seeded plants with each P within +-0.5 % of it."""
    rng = np.random.default_rng(seed)
    draws = [factors] + [{n: f * (1.0 + rng.uniform(-0.005, 0.005)) for n, f in factors.items()}
                         for _ in range(NEIGHBOURS - 1)]
    return [{n: getattr(NOMINAL, n) * f for n, f in d.items()} for d in draws]


def test_the_online_model_swings_up_and_catches_where_the_nominal_model_does_not():
    scenario = SCENARIOS['swing-up']
    nominal_failures = 0
    for seed, factors in enumerate((WEAK_A, WEAK_B)):
        for plant in neighbourhood(factors, seed):
            overrides = dict(plant, sample_rate=100.0, velocity_cutoff_hz=0.0, frequency=0.5)
            nominal = evaluate(scenario, apply_overrides(scenario.setup,
                                                         dict(overrides, online_model=False)))
            nominal_failures += not nominal['balanced']
            online = evaluate(scenario, apply_overrides(scenario.setup, overrides))
            # online model: one catch within the sweep's 10 s, held (by the law or, handed
            # back, by the LQR), on every plant
            assert online['balanced'] and online['swing_up_time_s'] < 10.0, online['transitions']
            modes = [t['to'] for t in online['transitions']]
            assert modes[:2] == ['SWING_UP', 'BALANCE'] and set(modes[2:]) <= {'BALANCE'}
            assert 'plant model P/P0' in online['transitions'][1]['reason']
    # the nominal model fails on 4 of the 8 (and on 4 with the libm of a CPU without FMA)
    assert nominal_failures >= 2


@pytest.mark.parametrize('rate, delay', [(100.0, 1), (1000.0, 0)])
def test_the_swing_up_teaches_the_online_model_the_arm_friction(rate, delay):
    # the catch's reason prints the estimate; the swing-up's reversals of the arm tell the
    # Coulomb torque from the viscous P6, with stiction too
    scenario = SCENARIOS['swing-up']
    for coulomb in (0.0, 0.05, 0.1):
        overrides = dict(sample_rate=rate, delay_samples=delay, counts_per_rev=4000,
                         coulomb_arm=coulomb, stiction_ratio=1.5)
        result = evaluate(scenario, apply_overrides(scenario.setup, overrides))
        caught = next(t['reason'] for t in result['transitions']
                      if t['reason'].startswith('caught'))
        learnt = float(caught.split('arm friction ')[1].split(' N m')[0])
        assert learnt == pytest.approx(coulomb, abs=0.15 * coulomb + 0.01), caught
