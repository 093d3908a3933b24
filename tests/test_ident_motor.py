# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The motor from the driver's volts (rip_ident.motor): what volts and angles can and cannot
tell apart, the floors on seeded perturbed plants and motors with the driver in the loop, the
pairing of driver/voltage with joint_states, the params file and the CLI's datasheet."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml

from rip_bringup.ident import IdentFitError, datasheet
from rip_ident.bagio import bridge_missed, on_sample_grid, pair_volts
from rip_ident.errors import FitError, RecordingError
from rip_ident.fit import identify
from rip_ident.headless import DriverMotor, run_experiment
from rip_ident.motor import identify_with_motor
from rip_ident.paramfile import load_base, write_params
from rip_ident.trials import perturbed_motor, perturbed_plant, run_motor_trial, trial_sensors
from rip_model.motor import MotorParams
from rip_model.regressor import NAMES

NOT_P6 = tuple(n for n in NAMES if n != 'P6')


@pytest.fixture(scope='module')
def recorded():
    """One experiment with the driver in the loop; the rig's motor is not the driver's."""
    true, motor = perturbed_plant(7), perturbed_motor(7)
    rec, _, _ = run_experiment(true, trial_sensors(250.0, 7),
                               motor=DriverMotor(motor, MotorParams()))
    return true, motor, rec


def test_volts_fix_p_only_per_torque_per_volt(recorded):
    _, motor, rec = recorded
    one = identify_with_motor([rec], motor)
    louder = replace(motor, amplifier_gain=motor.amplifier_gain * 1.1)   # a x 1.1
    other = identify_with_motor([rec], louder)
    for n in NOT_P6:
        assert other.P[n] == pytest.approx(1.1 * one.P[n], rel=1e-9), n
    assert other.motor.total_damping == pytest.approx(1.1 * one.motor.total_damping, rel=1e-9)
    assert other.validation_rms == pytest.approx(one.validation_rms, rel=1e-6)


def test_back_emf_and_arm_friction_are_seen_only_together(recorded):
    _, motor, rec = recorded
    one = identify_with_motor([rec], motor)
    # Ke x 1.5 and R x 1.5 keep A Kt N / R only if Kt and A follow: change Ke alone
    stronger = replace(motor, back_emf_constant=motor.back_emf_constant * 1.5)
    other = identify_with_motor([rec], stronger)
    for n in NOT_P6:
        assert other.P[n] == pytest.approx(one.P[n], rel=1e-12), n
    assert other.motor.total_damping == pytest.approx(one.motor.total_damping, rel=1e-12)
    shift = stronger.back_emf_damping - motor.back_emf_damping
    assert other.P['P6'] == pytest.approx(one.P['P6'] - shift, rel=1e-9)


def test_a_datasheet_back_emf_beyond_the_total_damping_is_refused(recorded):
    _, motor, rec = recorded
    with pytest.raises(FitError, match='exceeds the total arm damping'):
        identify_with_motor([rec], replace(motor, back_emf_constant=1.0))


def test_a_recording_without_volts_is_refused_with_the_reason(recorded):
    _, motor, rec = recorded
    plain = replace(rec, volts=None)
    with pytest.raises(RecordingError, match='no driver/voltage'):
        identify_with_motor([plain], motor)
    sparse = replace(rec, volts=np.where(np.arange(len(rec)) % 3 == 0, np.nan, rec.volts))
    with pytest.raises(RecordingError, match='missing for 33 %'):
        identify_with_motor([sparse], motor)


# Floors on seeded draws: P x U[0.7, 1.3], the rig's Kt, Ke, R, A x U[0.8, 1.2] while the
# driver converts with its defaults; rig sensors at 100 Hz and 250 Hz.
MOTOR_SEEDS = [(s, 250.0) for s in range(6)] + [(s, 100.0) for s in range(6, 9)]


@pytest.fixture(scope='module')
def motor_trials():
    return [run_motor_trial(seed, rate) for seed, rate in MOTOR_SEEDS]


def test_floors_with_the_datasheet_of_the_rig(motor_trials):
    for r in motor_trials:
        errors = r['rel_error']['volts, true datasheet']
        for n in NAMES:
            limit = 0.03 if n in ('P1', 'P2', 'P3', 'P4', 'P5') else 0.20
            assert abs(errors[n]) <= limit, (r['seed'], n, errors[n])
        assert max(r['validation_rms_rad']['volts, true datasheet'].values()) <= 0.05


def test_identifiable_combinations_within_floors_whatever_the_datasheet(motor_trials):
    for r in motor_trials:
        ratios = r['ratio_error']   # P_i / a and (P6 + b) / a, fitted with the defaults
        for n in ('P1', 'P2', 'P3', 'P4', 'P5'):
            assert abs(ratios[n]) <= 0.03, (r['seed'], n, ratios[n])
        assert abs(ratios['P6+b']) <= 0.05, (r['seed'], ratios['P6+b'])
        assert abs(ratios['P7']) <= 0.20, (r['seed'], ratios['P7'])


def test_the_fit_from_effort_carries_the_driver_s_motor_error(motor_trials):
    # effort = the driver's model of the torque: P comes out scaled by a_driver / a_rig
    for r in motor_trials:
        scale = MotorParams().torque_per_volt / MotorParams(**r['motor']).torque_per_volt
        for n in ('P1', 'P3', 'P4', 'P5'):
            assert r['rel_error']['effort'][n] == pytest.approx(scale - 1.0, abs=0.01), n


def test_volts_pair_with_the_joint_states_published_just_before():
    published = np.arange(10, dtype=np.int64) * 4_000_000          # 250 Hz
    volts = [(p + 30_000, float(i)) for i, p in enumerate(published) if i != 4]
    paired = pair_volts(published, volts)
    assert np.isnan(paired[4])
    assert paired[np.arange(10) != 4] == pytest.approx([0, 1, 2, 3, 5, 6, 7, 8, 9])


def test_driver_stamps_go_back_on_the_sample_grid_and_short_misses_are_bridged():
    period, n = 0.004, 2000
    k_true = np.delete(np.arange(n), [500, 1200, 1201, 1202, 1203])   # 1 and 4 instants missed
    late = np.zeros(len(k_true))
    late[::97] = 0.8 * period                    # late cycles: read up to a period late
    stamps = 0.25 + k_true * period * (1 + 5e-5) + 2e-5 + late   # stamp clock 50 ppm fast
    k, fitted, offset, keep = on_sample_grid(stamps)
    assert np.array_equal(k - k[0], k_true) and len(keep) == len(k_true)
    assert fitted == pytest.approx(period * (1 + 5e-5), rel=1e-9)
    columns = np.column_stack([k_true * 0.01, k_true * -0.02, k_true * 1.0])
    full, bridged, volts = bridge_missed(k, columns, k_true * 2.0)
    assert np.array_equal(full - full[0], np.delete(np.arange(n), [1200, 1201, 1202, 1203]))
    i = 500                                       # the filled instant
    assert bridged[i, :2] == pytest.approx([i * 0.01, i * -0.02])      # angles interpolated
    assert bridged[i, 2] == 501.0 and volts[i] == 1002.0               # held: the next sample's


def test_params_file_has_the_driver_s_motor_next_to_p(recorded, tmp_path):
    _, motor, rec = recorded
    with pytest.raises(FitError, match='motor_polarity -1'):
        identify_with_motor([rec], motor, polarity=-1)
    reversed_wiring = replace(rec, volts=-rec.volts)
    result = identify_with_motor([reversed_wiring], motor, polarity=-1)
    base = load_base('src/rip_bringup/params/rig.yaml')
    text = write_params(tmp_path / 'my_rig.yaml', result, base).read_text()
    driver = yaml.safe_load(text)['/rip/driver']['ros__parameters']
    assert driver['sample_rate'] == 250.0                       # the base kept
    assert driver['torque_constant'] == motor.torque_constant
    assert driver['amplifier_gain'] == motor.amplifier_gain and driver['motor_polarity'] == -1
    assert 'total arm damping P6 + b' in text


def test_the_datasheet_comes_from_the_base_then_motor_options():
    base = {'/rip/driver': {'ros__parameters': {'torque_constant': 0.05, 'motor_polarity': -1,
                                                'sample_rate': 250.0}}}
    motor, polarity = datasheet(base, ['armature_resistance=3.1'])
    assert (motor.torque_constant, motor.armature_resistance, polarity) == (0.05, 3.1, -1)
    assert motor.amplifier_gain == MotorParams().amplifier_gain
    with pytest.raises(IdentFitError, match="unknown name 'kt'"):
        datasheet(None, ['kt=0.1'])
    with pytest.raises(IdentFitError, match='armature_resistance must be a finite number > 0'):
        datasheet(None, ['armature_resistance=-1'])


# The fit from the volts at the rig's 100 Hz on seeded plants and motors, among them seed 112,
# where P2 (the least excited P: its interval is about ten times P1's) came out 3.4 % off
# with the former 6 Hz low-pass. At 100 Hz P2 is limited by the noise of the differentiated
# angles, which grows as f^2 in a velocity and f^4 in an acceleration: the band between
# 4.5 and 6 Hz adds that noise and next to no excitation (chirp <= 3 Hz).
VOLTS_100HZ_SEEDS = range(106, 116)


@pytest.fixture(scope='module')
def volts_100hz():
    out = []
    for seed in VOLTS_100HZ_SEEDS:
        true, motor = perturbed_plant(seed), perturbed_motor(seed)
        rec, _, _ = run_experiment(true, trial_sensors(100.0, seed),
                                   motor=DriverMotor(motor, MotorParams()))
        out.append((seed, true.as_dict(), motor, rec, identify_with_motor([rec], motor)))
    return out


def test_volts_at_100_hz_meet_the_floors_on_seeded_plants(volts_100hz):
    inside = []
    for seed, truth, _, _, fit in volts_100hz:
        for n in NAMES:
            limit = 0.03 if n in ('P1', 'P2', 'P3', 'P4', 'P5') else 0.20
            assert abs(fit.P[n] / truth[n] - 1.0) <= limit, (seed, n, fit.P[n], truth[n])
            inside.append(abs(fit.P[n] - truth[n]) <= fit.ci[n])
        assert max(fit.validation_rms.values()) <= 0.05, (seed, fit.validation_rms)
    assert np.mean(inside) >= 0.9


def test_the_band_above_the_excitation_only_widens_p2_at_100_hz(volts_100hz):
    ratios = []
    for _, _, motor, rec, fit in volts_100hz:
        wider = identify_with_motor([rec], motor, cutoff_hz=6.0, validate_model=False)
        ratios.append(fit.ci['P2'] / wider.ci['P2'])
    assert np.mean(ratios) < 0.9, ratios
