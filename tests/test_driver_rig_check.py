# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip rig check`: the sign verdicts, and the command as a user runs it on the sim backend."""

import subprocess
import sys

import pytest

from rip_driver.rig_check import PulseResponse, expected_directions, judge
from rip_model.params import PlantParams


def rip(*args, stdin=''):
    return subprocess.run([sys.executable, '-m', 'rip_bringup.cli', *args], input=stdin,
                          capture_output=True, text=True, timeout=60)


def test_expected_directions_from_the_model():
    # At hanging (cos q2 = -1): q1'' = P4 u / det > 0 and q2'' = P3 u / det > 0,
    # det = P1 P4 - P3^2 > 0.
    p = PlantParams()
    assert p.P1 * p.P4 - p.P3 ** 2 > 0 and p.P3 > 0 and p.P4 > 0
    assert expected_directions() == (1, 1)


@pytest.mark.parametrize('arm, pendulum, ok, text', [
    (1, 1, True, 'positive torque turns the arm positive'),
    (-1, -1, False, 'flip motor_polarity'),
    (-1, 1, False, 'flip arm_encoder_direction'),
    (1, -1, False, 'flip pendulum_encoder_direction'),
    (0, 0, False, 'the arm did not move'),
    (1, 0, False, 'the pendulum encoder did not change'),
])
def test_verdicts(arm, pendulum, ok, text):
    verdict = judge(PulseResponse(1.0, arm, pendulum, 0.05 * arm, 0.06 * pendulum), (1, 1))
    assert verdict.ok is ok and text in verdict.message


def test_sim_rig_passes_with_yes():
    result = rip('rig', 'check', '--backend', 'sim', '--yes', '--read-time', '0.2')
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert 'sim: simulated rig' in out and 'configured' in out
    assert 'timing: hardware' in out          # the sim emulates the card's clock
    assert 'q2  +3.1416 rad' in out                    # the hanging pendulum reads pi
    assert 'first motion +1' in out and 'output back at 0 V' in out
    assert 'ok: positive torque turns the arm positive' in out


@pytest.mark.parametrize('option, flip', [
    ('--motor-polarity', 'flip motor_polarity'),
    ('--arm-encoder-direction', 'flip arm_encoder_direction'),
    ('--pendulum-encoder-direction', 'flip pendulum_encoder_direction'),
])
def test_sim_rig_reports_a_wrong_sign(option, flip):
    result = rip('rig', 'check', '--backend', 'sim', '--yes', '--read-time', '0', option, '-1')
    assert result.returncode == 1, result.stderr
    assert f'FIX: {flip}' in result.stdout


@pytest.mark.parametrize('answer', ['', 'no\n'])
def test_no_pulse_without_confirmation(answer):
    result = rip('rig', 'check', '--backend', 'sim', '--read-time', '0', stdin=answer)
    assert result.returncode == 0, result.stderr
    assert 'Apply it? [y/N]' in result.stdout and 'motor pulse skipped' in result.stdout
    assert 'first motion' not in result.stdout


def test_pulse_after_yes_at_the_prompt():
    result = rip('rig', 'check', '--backend', 'sim', '--read-time', '0', stdin='y\n')
    assert result.returncode == 0, result.stderr
    assert 'ok: positive torque' in result.stdout


def test_missing_ni_driver_is_one_line():
    result = rip('rig', 'check', '--yes')              # default backend: nidaqmx
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in result.stderr
    assert lines[0].startswith('rip rig: error: NI-DAQmx driver not found')
    assert 'rip rig check --backend sim' in lines[0]


@pytest.mark.parametrize('args, message', [
    (['--pulse-voltage', '5'], '--pulse-voltage must be in (0, 3.0] V'),
    (['--pulse-time', '0'], '--pulse-time must be in (0, 1.0] s'),
    (['--arm-pulses-per-rev', '0'], 'arm_pulses_per_rev must be a positive integer'),
    (['--pendulum-pulses-per-rev', '-1'], 'pendulum_pulses_per_rev must be a positive integer'),
])
def test_bad_options(args, message):
    result = rip('rig', 'check', '--backend', 'sim', '--yes', *args)
    assert result.returncode == 2
    assert message in result.stderr
