"""`rip simulate` as a user runs it: a real subprocess, real files."""

import csv
import math
import subprocess
import sys

import pytest

from rip_sim.integrate import simulate_open_loop
from rip_sim.params import PlantParams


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
