# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The identification on the rig path: `rip launch rig --backend sim --experiment ident
--record` (the driver with its simulated card, in real time), then `rip ident fit` from the
driver's volts."""

from __future__ import annotations

import json

import pytest
import yaml

from graph_helpers import record_experiment, rip
from rip_model.motor import MotorParams
from rip_model.params import PlantParams


@pytest.fixture(scope='module')
def rig_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp('ident_rig')
    bag = out / 'bag'
    # 100 Hz (the paper's rate): a real-time loop on a loaded 2-core machine misses fewer
    # samples at 10 ms than at rig.yaml's 4 ms. A shorter experiment than the default (it runs
    # in real time): half the free swing and the chirp (the fit needs the held-out part).
    # The held-out part shorter too, and the hold at the end, which no fit reads.
    record_experiment('rig', bag, '--backend', 'sim', '--set', 'driver.sample_rate=100.0',
                      '--set', 'experiment.free_swing_time=7.5',
                      '--set', 'experiment.excitation_time=15.0',
                      '--set', 'experiment.validation_time=8.0',
                      '--set', 'experiment.stop_time=1.0')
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
