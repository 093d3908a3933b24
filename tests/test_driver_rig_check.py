# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip rig check`: the verdicts, the first-contact checks on the stand-in card, and the
command as a user runs it on the sim backend."""

import math
import subprocess
import sys

import pytest
from ni_standin import StandInCard, backend

from rip_driver import rig_check
from rip_driver.daq import DaqConfig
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


@pytest.mark.parametrize('turns, pulses, status, advice', [
    (1.0, 1000, 'pass', ''),
    (1.015, 1000, 'pass', ''),
    (-1.0, 1000, 'fail', 'flip arm_encoder_direction'),
    (0.24, 1000, 'fail', 'the encoder has about 240 pulses per rev'),
    (4.1667, 240, 'fail', 'the encoder has about 1000 pulses per rev'),
    (0.0, 1000, 'fail', 'the arm encoder did not count'),
])
def test_revolution_verdicts(turns, pulses, status, advice):
    result = rig_check.revolution_check('arm', 2 * math.pi * turns, pulses)
    assert result.status == status and advice in result.advice


def standin_daq(rate, **card_options):
    card = StandInCard(round(1e9 / rate), **card_options)
    daq, _ = backend([], DaqConfig(sample_rate=rate, loopback_input='Dev1/ai1'), card=card)
    return daq, card


def test_timing_check_on_the_standin_card():
    cards = []

    def open_daq(rate, stall_every=0):
        daq, card = standin_daq(rate)
        if stall_every:      # a wake-up 1.5 periods late every `stall_every` waits
            card.stalls = {n: card.period_ns * 3 // 2 for n in range(10, 10_000, stall_every)}
        cards.append(card)
        return daq
    result = rig_check.timing_check(open_daq, [100.0, 1000.0], 2.0)
    assert result.status == 'pass'
    assert result.found == ('100 Hz: 200 cycles, 0 late, 0 missed; 1000 Hz: 2000 cycles, 0 late, '
                            '0 missed')
    late = rig_check.timing_check(lambda rate: open_daq(rate, stall_every=50), [250.0], 2.0)
    assert late.status == 'fail' and '250 Hz: 10 late cycles of 500' in late.found
    assert 'lower sample_rate' in late.advice

    def failing(rate):
        daq = open_daq(rate)
        cards[-1].fail_with = -200279
        return daq
    error = rig_check.timing_check(failing, [100.0], 1.0)
    assert error.status == 'fail'
    assert ('100 Hz: after 0 cycles: NI-DAQmx error while waiting for the sample clock: '
            'Onboard device memory overflow. (NI-DAQmx error -200279)') in error.found


@pytest.mark.parametrize('semantics, three', [('newest', False), ('oldest', False),
                                              ('oldest', True)])
def test_skipped_edge_check_tells_the_semantics_and_passes_either_way(semantics, three):
    daq, card = standin_daq(250.0, semantics=semantics, loopback='Dev1/ai1',
                            read_reports_three_missed=three)

    def sleep(seconds):
        card.now_ns += round(seconds * 1e9)
    with daq:
        result = rig_check.skipped_edge_check(daq, -0.1, 0.1, sleep_s=sleep)
    assert result.status == 'pass', result
    name = 'newest' if semantics == 'newest' else 'oldest unread'
    said = 'three or more missed sample clocks' if three else f'returns the {name} sample'
    assert said in result.found and 'the last +0.100 V' in result.found


def test_output_zero_check_fails_when_the_output_stays_after_the_kill():
    register = [0.0]

    def hold(end):
        register[0] = 0.0 if end == 'close' else 1.5     # no guard: the voltage stays
    result = rig_check.output_zero_check(lambda: register[0], hold)
    assert result.status == 'fail' and 'after a SIGKILL +1.500 V' in result.found
    assert 'do not run the rig' in result.advice
    register[0] = 0.7
    result = rig_check.output_zero_check(lambda: register[0],
                                         lambda end: register.__setitem__(0, 0.0))
    assert result.status == 'fail' and 'before the driver opened the card' in result.advice


def test_first_contact_on_the_sim_rig():
    """The checks on the sim: the revolution fails (no hand turns a simulated joint). The
    timing check, whose late cycles depend on the machine's load, runs on the stand-in card
    above; here only that it is listed and runs."""
    result = rip('rig', 'check', '--backend', 'sim', '--yes', '--first-contact', '--read-time',
                 '0.1', '--timing-rates', '100', '--timing-seconds', '0.2',
                 '--pulse-time', '0.1', '--loopback-input', 'Dev1/ai1', stdin='\n\n\n\n')
    out = result.stdout
    assert result.returncode == 1, result.stderr
    for line in ('PASS    output-zero: at start +0.000 V, after an orderly close +0.000 V, after '
                 'a SIGKILL +0.000 V',
                 'FAIL    revolution (arm): arm: +0.0000 rad = +0.000 revolutions',
                 'PASS    skipped-edges: after ', 'timing: 100 Hz: 20 cycles, '):
        assert line in out, out
    assert 'output guard: the driver (pid' in out and 'exited without its safe stop' in out
    bogus = rip('rig', 'check', '--backend', 'sim', '--checks', 'timing,bogus')
    assert bogus.returncode == 2 and '--checks: unknown bogus' in bogus.stderr
