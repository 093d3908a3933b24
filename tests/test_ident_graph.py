# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The identification end to end over ROS: `rip launch sim --experiment ident --lockstep
--record` (plant, experiment node and recorder as processes), then `rip ident fit` on the bag;
and the CLI's one-line errors with nothing written. The rig path, in real time, is
test_ident_rig."""

from __future__ import annotations

import json

import pytest
import yaml

from graph_helpers import record_experiment, rip
from rip_model.params import PlantParams

TRUE = {'P1': 0.07, 'P4': 0.0118, 'P5': 0.56, 'P6': 0.01}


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
