# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip simulate` as a user runs it: a real subprocess, real files."""

import csv
import math
import random
import subprocess
import sys

import pytest

from rip_model.errors import IntegrationDivergedError, ModelError
from rip_model.integrate import (STEP_DOUBLING_TOLERANCE, rk4_step, rk4_step_checked,
                               simulate_open_loop)
from rip_model.params import PlantParams

HANGING = (0.0, math.pi, 0.0, 0.0)


def rip(*args):
    return subprocess.run([sys.executable, '-m', 'rip_bringup.cli', *args],
                          capture_output=True, text=True, timeout=60)


def write(path, text):
    path.write_text(text)
    return str(path)


@pytest.fixture
def torque_file(tmp_path):
    rows = ['time,torque'] + [f'{k * 0.01:.2f},{0.2 * math.sin(k * 0.05):.6f}' for k in range(300)]
    return write(tmp_path / 'torque.csv', '\n'.join(rows) + '\n')


def test_matches_in_process_run_to_the_bit(torque_file, tmp_path):
    out = tmp_path / 'out.csv'
    result = rip('simulate', torque_file, '--x0', '0,3.0,0,0.5', '--set', 'P6=0.01',
                 '--out', str(out))
    assert result.returncode == 0, result.stderr
    with open(torque_file) as f:
        torques = [float(r['torque']) for r in csv.DictReader(f)]
    expected = simulate_open_loop(PlantParams(P6=0.01), (0.0, 3.0, 0.0, 0.5), torques, 0.01, 0.001)
    with open(out) as f:
        reader = csv.reader(f)
        assert next(reader) == ['time', 'arm_angle', 'pendulum_angle', 'arm_velocity',
                                'pendulum_velocity']
        rows = [[float(c) for c in r] for r in reader]
    assert len(rows) == len(torques)
    assert [tuple(r[1:]) for r in rows] == expected
    assert rows[0][1:] == [0.0, 3.0, 0.0, 0.5]


def test_default_start_is_hanging_at_rest(tmp_path):
    f = write(tmp_path / 't.csv', 'time,torque\n0,0\n0.001,0\n0.002,0\n')
    result = rip('simulate', f)
    assert result.returncode == 0, result.stderr
    last = result.stdout.strip().splitlines()[-1].split(',')
    assert float(last[2]) == pytest.approx(math.pi)


@pytest.mark.parametrize('content, message', [
    ('time,voltage\n0,1\n0.001,1\n', 'missing column(s) torque'),
    ('time,torque\n0,1\n0.001,abc\n', "torque 'abc' is not a number"),
    ('time,torque\n0,1\n0.001,1\n0.003,1\n', 'non-uniform time step'),
    ('time,torque\n0,1\n0.001,nan\n', 'expected a finite number'),
    ('', 'is empty'),
])
def test_bad_input_gives_one_line_and_exit_2(tmp_path, content, message):
    result = rip('simulate', write(tmp_path / 'bad.csv', content))
    assert result.returncode == 2
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert 'Traceback' not in result.stderr


@pytest.mark.parametrize('args, message', [
    (['--set', 'P1=-1'], '--set P1: -1 is out of range [0, inf]'),
    (['--set', 'P8=1'], '--set P8: not a plant model parameter (P1..P7)'),
    (['--x0', '1,2'], '--x0 expects four'),
    (['--dt', '0.003'], 'not a whole multiple'),
])
def test_bad_options_give_one_line_and_exit_2(torque_file, args, message):
    result = rip('simulate', torque_file, *args)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert 'Traceback' not in result.stderr


def test_missing_file():
    result = rip('simulate', '/nonexistent/t.csv')
    assert result.returncode == 2 and 'cannot read' in result.stderr


def test_help_explains_itself():
    result = rip('simulate', '--help')
    assert result.returncode == 0 and 'time,torque' in result.stdout


# --- the refusal of a torque RK4 cannot follow at the step given (step doubling) ------------

def torque_csv(tmp_path, torques, period=0.001, name='t.csv'):
    rows = ['time,torque'] + [f'{k * period:.6f},{u!r}' for k, u in enumerate(torques)]
    return write(tmp_path / name, '\n'.join(rows) + '\n')


def first_unfollowed_state(params, x0, torques, h):
    """
    Index of the first state behind a step of h whose step doubling fails, by the definition.

    One RK4 step of h against two of h/2 from the same state; the difference over 1 rad
    (angles) or over the step's speed, at least 1 rad/s (velocities), must stay <= 1 %.
    Written out with rk4_step here, independently of the compiled check.
    """
    x = x0
    for k, u in enumerate(torques[:-1]):
        full = rk4_step(params, x, u, 0.0, h)
        half = rk4_step(params, rk4_step(params, x, u, 0.0, h / 2), u, 0.0, h / 2)
        speed = max(1.0, *(abs(v) for v in (*x[2:], *full[2:])))
        scales = (1.0, 1.0, speed, speed)
        diffs = [abs(a - b) / s for a, b, s in zip(full, half, scales)]
        if not all(d <= 0.01 for d in diffs):
            return k + 1
        x = full
    return None


def swing_torques(seconds, period=0.001):
    """
    About 1 N m as a swing-up would give it, `seconds` long in rows of `period` [s].

    A square wave at the pendulum's own frequency, then a sine, then random (fixed seed).
    """
    rng = random.Random(7)
    n = round(seconds / period)
    third = n // 3
    return ([1.0 if math.sin(6.2 * k * period) >= 0 else -1.0 for k in range(third)]
            + [math.sin(2 * math.pi * 0.7 * k * period) for k in range(third)]
            + [rng.uniform(-1.0, 1.0) for _ in range(n - 2 * third)])


def test_torque_of_1e6_at_1ms_is_refused_with_time_reason_and_no_output(tmp_path):
    f = torque_csv(tmp_path, [1e6, 1e6, 1e6])      # printed 1e29 rad/s and exited 0 before
    result = rip('simulate', f)
    assert result.returncode == 2
    assert result.stdout == ''
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    line = lines[0]
    # the first state the step from t = 0 s cannot reach: t = 0.001 s, the file's line 3
    assert line.startswith('rip simulate: error: the simulation diverged: RK4 step error '
                           'above tolerance at t = 0.001 s (row 3): '), line
    assert 'one RK4 step of 0.001 s and two of 0.0005 s differ by' in line
    assert 'more than 1% of its scale' in line and 'torque 1e+06 N m' in line
    assert line.endswith('use a smaller --dt or a smaller torque'), line


def test_a_refused_run_neither_creates_nor_touches_the_output_file(tmp_path):
    f = torque_csv(tmp_path, [1e6, 1e6, 1e6])
    new, old = tmp_path / 'new.csv', tmp_path / 'old.csv'
    old.write_text('precious\n')
    for out in (new, old):
        result = rip('simulate', f, '--out', str(out))
        assert result.returncode == 2 and result.stdout == ''
        assert 'at t = 0.001 s' in result.stderr
    assert not new.exists()
    assert old.read_text() == 'precious\n'


def test_non_finite_is_named_as_such_at_the_first_bad_row(tmp_path):
    # ten RK4 steps per row: the state at the end of the first row is already NaN
    f = torque_csv(tmp_path, [1e6, 1e6, 1e6], period=0.01)
    result = rip('simulate', f)
    assert result.returncode == 2 and result.stdout == ''
    assert 'the simulation diverged: non-finite state at t = 0.01 s (row 3): ' in result.stderr
    assert 'smaller --dt or a smaller torque' in result.stderr


def test_refusal_time_is_where_step_doubling_first_fails(tmp_path):
    # A constant 1e3 N m at 1 ms: RK4 follows it until the arm passes about 2600 rad/s
    # (0.1 s); the same file at --dt 0.1 ms is followed to the end.
    torques = [1e3] * 150
    expected = first_unfollowed_state(PlantParams(), HANGING, torques, 0.001)
    assert expected is not None and 50 < expected < 149
    result = rip('simulate', torque_csv(tmp_path, torques))
    assert result.returncode == 2 and result.stdout == ''
    assert f'RK4 step error above tolerance at t = {expected * 0.001:g} s ' \
           f'(row {expected + 2})' in result.stderr, result.stderr
    finer = rip('simulate', torque_csv(tmp_path, torques), '--dt', '0.0001')
    assert finer.returncode == 0, finer.stderr
    assert len(finer.stdout.strip().splitlines()) == 1 + len(torques)


def test_borderline_good_torque_passes_and_is_not_changed_by_the_check(tmp_path):
    # 300 N m for 0.2 s: the arm reaches 770 rad/s and the worst step differs by 1.2e-3 of
    # its scale, within a factor of ten of the tolerance - yet still followed.
    torques = [300.0] * 200
    assert first_unfollowed_state(PlantParams(), HANGING, torques, 0.001) is None
    worst, x = 0.0, HANGING
    for u in torques[:-1]:
        x, e, _ = rk4_step_checked(PlantParams(), x, u, 0.0, 0.001)
        worst = max(worst, e)
    assert 1e-3 < worst < STEP_DOUBLING_TOLERANCE
    result = rip('simulate', torque_csv(tmp_path, torques))
    assert result.returncode == 0, result.stderr
    rows = [tuple(float(c) for c in r.split(',')[1:]) for r in result.stdout.splitlines()[1:]]
    assert rows == simulate_open_loop(PlantParams(), HANGING, torques, 0.001, 0.001)


def test_the_last_torque_is_not_checked_as_no_printed_state_depends_on_it(tmp_path):
    torques = [0.0, 0.0, 1e6]
    result = rip('simulate', torque_csv(tmp_path, torques))
    assert result.returncode == 0, result.stderr
    rows = [tuple(float(c) for c in r.split(',')[1:]) for r in result.stdout.splitlines()[1:]]
    assert rows == simulate_open_loop(PlantParams(), HANGING, torques, 0.001, 0.001)
    assert max(abs(v) for v in rows[-1][2:]) < 1e-15       # at rest, 1e6 N m not yet applied


@pytest.mark.parametrize('period, dt', [(0.001, 0.001), (0.01, 0.001), (0.01, 0.01)])
def test_swing_torques_pass_with_margin_and_bitwise_as_before(period, dt):
    torques = swing_torques(20.0, period)
    params = PlantParams()
    unchecked = simulate_open_loop(params, HANGING, torques, period, dt)
    assert simulate_open_loop(params, HANGING, torques, period, dt, check=True) == unchecked
    worst = 0.0
    x = HANGING
    for u in torques[:-1]:
        for _ in range(round(period / dt)):
            x, e, _ = rk4_step_checked(params, x, u, 0.0, dt)
            worst = max(worst, e)
    assert worst < STEP_DOUBLING_TOLERANCE / 100, worst    # at dt = 1 ms: about 1e-10
    assert max(abs(v) for s in unchecked for v in s[2:]) > 3.0    # it did swing


def test_swing_torques_through_the_command(tmp_path):
    torques = swing_torques(6.0)
    result = rip('simulate', torque_csv(tmp_path, torques), '--out', str(tmp_path / 'o.csv'))
    assert result.returncode == 0 and result.stderr == '', result.stderr
    with open(tmp_path / 'o.csv') as f:
        rows = [tuple(float(c) for c in r[1:]) for r in list(csv.reader(f))[1:]]
    assert rows == simulate_open_loop(PlantParams(), HANGING, torques, 0.001, 0.001)


def test_checked_step_is_rk4_step_to_the_bit():
    params, x = PlantParams(P6=0.01), (0.3, 2.0, -1.5, 4.0)
    for u in (0.0, 1.0, -0.7, 300.0, 1e6):
        state, e, i = rk4_step_checked(params, x, u, 0.0, 0.001)
        assert state == rk4_step(params, x, u, 0.0, 0.001)
        assert (e <= STEP_DOUBLING_TOLERANCE) == (u != 1e6) and i in (-1, 0, 1, 2, 3)


def test_core_error_carries_the_state_index():
    with pytest.raises(IntegrationDivergedError) as caught:
        simulate_open_loop(PlantParams(), HANGING, [0.0, 1e6, 1e6], 0.001, 0.001, check=True)
    assert caught.value.sample == 2 and caught.value.what == 'RK4 step error above tolerance'
    assert isinstance(caught.value, ModelError)
