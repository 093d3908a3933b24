# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""rip_ident's pure core: the regressor against rip_model.dynamics, smoothing, the experiment's
safety, the fit's floors on seeded perturbed plants and its errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rip_ident import smoothing
from rip_ident.errors import ExcitationError, IdentParameterError
from rip_ident.experiment import ExperimentConfig, IdentExperiment
from rip_ident.fit import identify
from rip_ident.headless import run_experiment
from rip_ident.recording import Recording
from rip_ident.trials import perturbed_plant, run_trial, trial_sensors
from rip_model.dynamics import accelerations, coriolis_matrix, friction_vector, gravity_vector, mass_matrix
from rip_model.effects import PlantEffects
from rip_model.params import PlantParams
from rip_model.regressor import NAMES, generalized_forces, regressor, regressor_jacobian
from rip_sim.sensors import SensorParams


def test_regressor_times_p_is_the_torque_the_dynamics_answer_to():
    rng = np.random.default_rng(3)
    for seed in range(20):
        p = perturbed_plant(seed)
        x = (rng.uniform(-3, 3), rng.uniform(-4, 4), rng.uniform(-8, 8), rng.uniform(-10, 10))
        u, d = rng.uniform(-1, 1, 2)
        a1, a2 = accelerations(p, x, u, d)
        tau = generalized_forces(list(p.as_dict().values()), [x[1]], [x[2]], [x[3]], [a1], [a2])
        np.testing.assert_allclose(tau[0], [u, d], atol=1e-12)
        # and term by term against the matrices of eq. (1)
        m = mass_matrix(p, x[1]) @ [a1, a2] + coriolis_matrix(p, x[1], x[2], x[3]) @ x[2:] \
            + gravity_vector(p, x[1]) + friction_vector(p, x[2], x[3])
        np.testing.assert_allclose(tau[0], m, atol=1e-12)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    q2, d1, d2, dd1, dd2 = rng.uniform(-3, 3, 5)
    j = regressor_jacobian([q2], [d1], [d2])[0]
    h = 1e-6
    base = np.array([d1, d2, dd1, dd2])
    for i in range(4):
        plus, minus = base.copy(), base.copy()
        plus[i] += h
        minus[i] -= h
        num = (regressor([q2], *plus[:, None]) - regressor([q2], *minus[:, None]))[0] / (2 * h)
        np.testing.assert_allclose(j[:, i, :], num, atol=1e-6)


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_smoothing_differentiates_a_sine_without_lag(rate):
    t = np.arange(0.0, 10.0, 1.0 / rate)
    w = 2 * math.pi * 1.1
    taps = smoothing.lowpass_taps(1.0 / rate)
    x, dx, ddx = smoothing.derivatives(np.sin(w * t), 1.0 / rate, taps)
    m = smoothing.margin(taps)
    inner = slice(m, len(t) - m)
    # symmetric taps: a real gain at 1.1 Hz (no phase), a little below 1 in the roll-off
    k = np.arange(len(taps)) - len(taps) // 2
    gain = float(np.sum(taps * np.cos(w * k / rate)))
    assert 0.9 < gain < 1.0
    np.testing.assert_allclose(dx[inner], gain * w * np.cos(w * t[inner]), atol=2e-3 * w)
    np.testing.assert_allclose(ddx[inner], -gain * w * w * np.sin(w * t[inner]),
                               atol=3e-3 * w * w)


def test_experiment_respects_torque_limit_and_ends_at_rest_with_zero_torque():
    cfg = ExperimentConfig()
    rec, exp, truth = run_experiment(perturbed_plant(7), trial_sensors(250.0, 7), cfg)
    assert exp.done and not exp.aborted
    assert [n for n, _ in exp.events] == ['settle', 'pump', 'free_swing', 'arm_excitation',
                                          'damp', 'validation', 'stop', 'done']
    assert np.max(np.abs(rec.effort)) <= cfg.torque_limit + 1e-12
    assert np.max(np.abs(truth[:, 0])) < cfg.arm_limit
    done = rec.phase_mask(['done'])
    assert done.sum() > 10 and np.all(rec.effort[done][1:] == 0.0)
    assert abs(truth[-1, 2]) < 0.05          # the arm at rest at the end
    free = rec.phase_mask(['free_swing'])
    assert np.ptp(rec.q2[free]) / 2 > 0.3     # the pendulum did swing


def test_experiment_stops_when_the_arm_leaves_its_limit():
    exp = IdentExperiment(ExperimentConfig(arm_limit=0.1))
    exp.step(0.0, (0.0, math.pi, 0.0, 0.0))
    u = exp.step(0.01, (0.5, math.pi, 0.0, 0.0))
    assert exp.phase == 'stop' and 'arm_limit' in exp.aborted and u < 0.0   # PD back home
    assert exp.step(0.02, (math.nan, 0, 0, 0)) == 0.0 and exp.done


def test_bad_experiment_config_is_refused_with_the_reason():
    with pytest.raises(IdentParameterError, match='chirp_f1'):
        ExperimentConfig(chirp_f0=3.0, chirp_f1=1.0)


def test_no_free_swing_gives_the_clear_error():
    t = np.arange(0, 30, 0.01)
    rec = Recording(t, 0.3 * np.sin(t), np.full_like(t, math.pi), 0.1 * np.sin(t))
    with pytest.raises(ExcitationError, match='pendulum never moved more than 0.02 rad: '
                                              'no free-swing data'):
        identify([rec])
    still = Recording(t, np.zeros_like(t), math.pi + 0.3 * np.sin(6 * t), 0.1 * np.sin(t))
    with pytest.raises(ExcitationError, match='arm never moved'):
        identify([still])


def test_fit_is_within_half_a_percent_on_ideal_sensors():
    true = perturbed_plant(11)
    rec, _, _ = run_experiment(true, SensorParams(sample_rate=1000.0))
    res = identify([rec])
    for n in NAMES:
        assert res.P[n] == pytest.approx(true.as_dict()[n], rel=5e-3), n


# The floors of issue 11 on seeded perturbed plants with rig sensors (4000 counts/rev,
# 0.001 rad angle noise, velocities from counts).
FLOOR_SEEDS = range(10)


@pytest.fixture(scope='module')
def trials_1khz():
    return [run_trial(s, 1000.0) for s in FLOOR_SEEDS]


@pytest.fixture(scope='module')
def trials_100hz():
    return [run_trial(s, 100.0) for s in FLOOR_SEEDS]


def _check_floors(trials, coverage=0.9, tight=('P1', 'P2', 'P3', 'P4', 'P5')):
    for r in trials:
        for n in NAMES:
            limit = 0.03 if n in tight else 0.20
            assert abs(r['rel_error'][n]) <= limit, (r['seed'], n, r['rel_error'][n])
        assert max(r['validation_rms_rad'].values()) <= 0.05, (r['seed'], r['validation_rms_rad'])
    inside = sum(sum(r['inside'].values()) for r in trials) / (7 * len(trials))
    assert inside >= coverage, inside


def test_floors_at_1khz(trials_1khz):
    _check_floors(trials_1khz)


def test_floors_at_100hz(trials_100hz):
    _check_floors(trials_100hz)


# The rig's effects, a different size on each seed (stiction too, which the fit does not
# model): each dry friction within 10 % + 0.002 N m, the pendulum offset within 0.002 rad
# (the encoder's quantization is part of what it reads); the dead-zone, which a stuck arm's
# static friction inflates, within 10 % + 0.012 N m, and P1..P5 within 6 %.
EFFECT_CASES = [(PlantEffects(coulomb_arm=0.05, coulomb_pendulum=0.002, stiction_ratio=1.5),
                 0.03),
                (PlantEffects(coulomb_arm=0.02, coulomb_pendulum=0.004, deadzone=0.03), -0.03),
                (PlantEffects(coulomb_arm=0.08, stiction_ratio=1.2, deadzone=0.01), 0.06)]


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_the_dry_friction_dead_zone_and_pendulum_offset_are_identified(rate):
    for seed, (effects, offset) in enumerate(EFFECT_CASES, start=30):
        r = run_trial(seed, rate, effects=effects, pendulum_zero_offset=offset)
        got, true = r['effects'], r['true_effects']
        for name, slack in (('coulomb_arm', 0.002), ('coulomb_pendulum', 0.002),
                            ('deadzone', 0.012)):
            assert abs(got[name] - true[name]) <= 0.1 * true[name] + slack, (seed, name, got)
        assert abs(got['pendulum_zero_offset'] - offset) <= 0.002, (seed, got)
        for n in ('P1', 'P2', 'P3', 'P4', 'P5'):
            assert abs(r['rel_error'][n]) <= 0.06, (seed, n, r['rel_error'][n])
        assert max(r['validation_rms_rad'].values()) <= 0.05, (seed, r['validation_rms_rad'])


def test_lost_samples_are_fitted_around(trials_1khz):
    true = perturbed_plant(21)
    rec, _, _ = run_experiment(true, trial_sensors(250.0, 21))
    keep = np.ones(len(rec), dtype=bool)
    rng = np.random.default_rng(0)
    for start in rng.integers(0, len(rec) - 30, 40):     # 40 holes of up to 25 samples
        keep[start:start + rng.integers(1, 25)] = False
    holed = Recording(rec.t[keep], rec.q1[keep], rec.q2[keep], rec.effort[keep], rec.phases)
    res = identify([holed])
    for n in ('P1', 'P3', 'P4', 'P5'):
        assert res.P[n] == pytest.approx(true.as_dict()[n], rel=0.03), n
    assert max(res.validation_rms.values()) <= 0.05


def test_an_outlier_burst_does_not_move_the_fit():
    true = perturbed_plant(5)
    rec, _, _ = run_experiment(true, trial_sensors(250.0, 5))
    clean = identify([rec])
    spoiled = Recording(rec.t, rec.q1.copy(), rec.q2, rec.effort.copy(), rec.phases)
    for start in np.flatnonzero(rec.phase_mask(['arm_excitation']))[500::2000]:
        spoiled.q1[start:start + 5] += 0.03      # encoder glitches: 5 samples off by 0.03 rad
    res = identify([spoiled])
    assert res.outliers > 0
    from rip_ident import fit
    fit.MAX_OUTLIERS, saved = 0.0, fit.MAX_OUTLIERS
    fit.OUTLIER_SIGMAS, saved_sigmas = 1e9, fit.OUTLIER_SIGMAS
    try:
        plain = identify([spoiled])
    finally:
        fit.MAX_OUTLIERS, fit.OUTLIER_SIGMAS = saved, saved_sigmas
    for n in ('P1', 'P3', 'P4', 'P5'):   # pruned: close to the clean fit, closer than unpruned
        assert res.P[n] == pytest.approx(clean.P[n], rel=0.01), n
        assert abs(res.P[n] - clean.P[n]) < abs(plain.P[n] - clean.P[n]), n


def test_params_file_sets_plant_and_model_on_top_of_a_base(tmp_path):
    import yaml
    from rip_ident.fit import FitResult
    from rip_ident.paramfile import load_base, write_params
    values = {n: v * 1.1 for n, v in PlantParams().as_dict().items()}
    result = FitResult(values, {n: 0.01 * v for n, v in values.items()},
                       {'arm': 0.01, 'pendulum': 0.001}, 100, 0, ['bags/a', 'bags/b'])
    base = load_base('src/rip_bringup/params/rig.yaml')
    path = write_params(tmp_path / 'my_rig.yaml', result, base)
    text = path.read_text()
    doc = yaml.safe_load(text)
    assert doc['/rip/driver'] == base['/rip/driver']                       # the base kept
    assert (doc['/rip/controller']['ros__parameters']['control_rate']
            == base['/rip/controller']['ros__parameters']['control_rate'])
    assert doc['/rip/controller']['ros__parameters']['model'] == values
    assert doc['/rip/plant']['ros__parameters'] == values
    assert 'bags/a, bags/b' in text.splitlines()[1] and text.startswith('# Identified')
    assert [p.name for p in tmp_path.iterdir()] == ['my_rig.yaml']          # no temporary left


def _with_effects(effects: dict, ci: dict):
    from rip_ident.fit import FitResult
    values = PlantParams().as_dict()
    return FitResult(values, {**{n: 0.01 * v for n, v in values.items()}, **ci},
                     {'arm': 0.01, 'pendulum': 0.001}, 100, 0, ['bags/a'], effects=effects)


def test_params_file_tells_the_controller_only_the_losses_the_fit_is_sure_of(tmp_path):
    import yaml
    from rip_controller.gains import ControllerParams
    from rip_ident.errors import IdentError
    from rip_ident.paramfile import controller_values, write_params
    ci = {'coulomb_arm': 0.002, 'coulomb_pendulum': 0.001, 'pendulum_zero_offset': 0.001,
          'deadzone': 0.004}
    effects = {'coulomb_arm': 0.05, 'coulomb_pendulum': 0.002, 'pendulum_zero_offset': 0.15,
               'deadzone': 0.003}                            # the dead-zone within its interval
    doc = yaml.safe_load(write_params(tmp_path / 'rig.yaml', _with_effects(effects, ci))
                         .read_text())
    plant = doc['/rip/plant']['ros__parameters']
    assert {k: plant[k] for k in effects} == effects          # the twin gets all of them
    controller = doc['/rip/controller']['ros__parameters']
    assert controller['arm_friction_compensation'] == 0.05
    assert controller['deadzone_compensation'] == 0.0
    assert controller['pendulum_offset'] == 0.15              # beyond the default limit ...
    told = ControllerParams().with_values(**controller_values(controller))
    assert told.pendulum_offset_limit == pytest.approx(0.225)   # ... which the file widens
    with pytest.raises(IdentError, match='hanging still'):
        write_params(tmp_path / 'bad.yaml',
                     _with_effects({**effects, 'pendulum_zero_offset': 0.7}, ci))
    assert not (tmp_path / 'bad.yaml').exists()


def test_the_offset_rounds_refilter_every_column_that_moves_with_q2():
    # the fit filters the columns free of q2 once and only those that depend on q2 again per
    # offset round (fit.ANGLE_COLUMNS): rows at an offset after rows at 0 are the rows a fresh
    # recording gives at that offset, and a column outside ANGLE_COLUMNS does not move
    from rip_ident import fit
    rec, _, _ = run_experiment(perturbed_plant(3), trial_sensors(100.0, 3))
    reused = fit._Recording(rec, smoothing.DEFAULT_CUTOFF_HZ)
    at_zero = reused.rows(0.0)
    again = reused.rows(0.02)
    fresh = fit._Recording(rec, smoothing.DEFAULT_CUTOFF_HZ).rows(0.02)
    for name in ('arm_x', 'arm_y', 'pend_x'):
        np.testing.assert_array_equal(getattr(again, name), getattr(fresh, name))
    moved = {c for c in range(fit.COLUMNS)
             if not np.array_equal(at_zero.arm_x[:, c], again.arm_x[:, c])}
    moved |= {fit.COLUMNS + c for c in range(fit.COLUMNS)
              if not np.array_equal(at_zero.pend_x[:, c], again.pend_x[:, c])}
    assert moved == set(fit.ANGLE_COLUMNS)
