# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The identification end to end over ROS: `rip launch sim --experiment ident --lockstep
--record` (plant, experiment node and recorder as processes), then `rip ident fit` on the bag;
the same on the rig path, `rip launch rig --backend sim --experiment ident --record` (the
driver with its simulated card, in real time), fitted from the driver's volts; and the CLI's
one-line errors with nothing written."""

from __future__ import annotations

import json

import pytest
import yaml

from graph_helpers import rip
from rip_model.motor import MotorParams
from rip_model.params import PlantParams

TRUE = {'P1': 0.07, 'P4': 0.0118, 'P5': 0.56, 'P6': 0.01}


def record_experiment(node_set: str, bag, *args: str) -> None:
    """`rip launch NODE_SET --experiment ident --record BAG ARGS...`, which must end well."""
    run = rip('launch', node_set, '--experiment', 'ident', '--record', str(bag), *args,
              timeout=400)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert 'experiment exited with code 0' in run.stdout


@pytest.fixture(scope='module')
def ident_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp('ident')
    bag = out / 'bag'
    sets = ['--set', 'plant.sample_rate=250.0', '--set', 'plant.counts_per_rev=4000',
            '--set', 'plant.angle_noise_std=0.001', '--set', 'plant.velocity_from_angles=true',
            '--set', 'plant.velocity_cutoff_hz=30.0']
    for k, v in TRUE.items():
        sets += ['--set', f'plant.{k}={v}']
    record_experiment('sim', bag, '--lockstep', *sets)
    return out, bag


def test_fit_of_the_recorded_experiment_finds_the_plant(ident_bag):
    out, bag = ident_bag
    target = out / 'my_rig.yaml'
    fit = rip('ident', 'fit', str(bag), '--out', str(target), '--json', '--plot',
              str(out / 'plots'), timeout=120)
    assert fit.returncode == 0, fit.stderr
    result = json.loads(fit.stdout.strip().splitlines()[-1])
    truth = {**PlantParams().as_dict(), **TRUE}
    for n in ('P1', 'P3', 'P4', 'P5'):
        assert result[n] == pytest.approx(truth[n], rel=0.03), n
    for n in ('P6', 'P7'):
        assert result[n] == pytest.approx(truth[n], rel=0.2), n
    effects = ('coulomb_arm', 'coulomb_pendulum', 'pendulum_zero_offset', 'deadzone')
    assert set(result['ci']) == {*truth, *effects} and all(v > 0 for v in result['ci'].values())
    # the simulated plant has none of the rig's effects: the fit finds about none
    assert abs(result['pendulum_zero_offset']) <= 0.002, result
    assert all(result[n] <= 0.005 for n in ('coulomb_arm', 'coulomb_pendulum', 'deadzone'))
    assert result['validation_rms_rad']['arm'] <= 0.05
    assert result['validation_rms_rad']['pendulum'] <= 0.05
    doc = yaml.safe_load(target.read_text())
    assert doc['/rip/plant']['ros__parameters']['P5'] == pytest.approx(result['P5'])
    assert doc['/rip/controller']['ros__parameters']['model']['P1'] == pytest.approx(result['P1'])
    assert str(bag) in target.read_text().splitlines()[1]
    assert (out / 'plots' / 'validation_0.png').stat().st_size > 10000


@pytest.fixture(scope='module')
def rig_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp('ident_rig')
    bag = out / 'bag'
    # 100 Hz (the paper's rate): a real-time loop on a loaded 2-core machine misses fewer
    # samples at 10 ms than at rig.yaml's 4 ms. A shorter experiment than the default (it runs
    # in real time): half the free swing and the chirp (the fit needs the held-out part).
    record_experiment('rig', bag, '--backend', 'sim', '--set', 'driver.sample_rate=100.0',
                      '--set', 'experiment.free_swing_time=7.5',
                      '--set', 'experiment.excitation_time=15.0')
    return out, bag


def test_the_rig_path_is_fitted_from_the_driver_s_volts(rig_bag):
    out, bag = rig_bag
    target = out / 'my_rig.yaml'
    fit = rip('ident', 'fit', str(bag), '--base', 'src/rip_bringup/params/rig.yaml',
              '--out', str(target), '--json', timeout=120)
    assert fit.returncode == 0, fit.stderr
    result = json.loads(fit.stdout.strip().splitlines()[-1])
    truth = PlantParams().as_dict()   # the sim card's plant; its motor is the driver's model
    for n in ('P1', 'P2', 'P3', 'P4', 'P5'):
        assert result[n] == pytest.approx(truth[n], rel=0.03), n
    for n in ('P6', 'P7'):
        assert result[n] == pytest.approx(truth[n], rel=0.2), n
    assert max(result['validation_rms_rad'].values()) <= 0.05
    motor = MotorParams()
    assert result['motor']['total_damping'] == pytest.approx(
        truth['P6'] + motor.back_emf_damping, rel=0.1)
    driver = yaml.safe_load(target.read_text())['/rip/driver']['ros__parameters']
    assert driver['sample_rate'] == 250.0                     # the base's, kept
    assert driver['torque_constant'] == motor.torque_constant
    assert driver['amplifier_gain'] == motor.amplifier_gain


def test_bag_without_the_topics_is_one_line_exit_2_and_nothing_written(tmp_path):
    fixture = 'tests/fixtures/small_run'
    target = tmp_path / 'x.yaml'
    run = rip('ident', 'fit', str(tmp_path / 'missing'), '--out', str(target))
    assert run.returncode == 2 and run.stderr.count('\n') == 1 and 'no such bag' in run.stderr
    run = rip('ident', 'fit', fixture, '--out', str(target))
    assert run.returncode == 2 and run.stderr.count('\n') == 1, run.stderr
    assert 'Traceback' not in run.stderr and not target.exists()


@pytest.mark.parametrize('node_set, first', [('sim', 'plant'), ('rig', 'driver')])
def test_experiment_replaces_reference_and_controller(node_set, first):
    from rip_bringup.cli import build_parser
    from rip_bringup.launch import plan
    args = build_parser().parse_args(['launch', node_set, '--experiment', 'ident', '--record',
                                      'bags/x', '--set', 'experiment.torque_limit=0.5'])
    nodes, _, parameters, node_args = plan(args)
    assert [n.name for n in nodes] == [first, 'experiment', 'recorder']
    assert parameters['experiment'] == {'torque_limit': 0.5}
    assert node_args['recorder'] == ('-o', 'bags/x')
