# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip bag info` and `rip bag recover` as a user runs them: real subprocesses, real files."""

import shutil
import subprocess
import sys

import pytest

from bag_checks import FIXTURE, rip, three_reader_counts


def test_info_lists_duration_topics_counts_rates_and_qos():
    result = rip('bag', 'info', str(FIXTURE))
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert 'duration:   1.5' in out and 'messages:   911' in out
    lines = {line.split()[0]: line.split() for line in out.splitlines() if line.startswith('  /')}
    assert lines['/rip/joint_states'][1:4] == ['sensor_msgs/msg/JointState', '300', 'msgs']
    assert float(lines['/rip/joint_states'][4]) == pytest.approx(200.0, rel=0.01)
    assert lines['/rip/controller/mode'][-2:] == ['reliable', 'transient_local']
    assert lines['/rip/torque_cmd'][-2:] == ['reliable', 'volatile']
    assert 'KiB' in out and 'recorded:   on ' in out


def test_the_bag_parser_imports_no_numpy():
    # rip bag analyze has numpy's OpenBLAS start one thread, which holds only when numpy is
    # imported after the parser is built (rip_bringup.bag._one_blas_thread)
    code = ('import sys; from rip_bringup.cli import build_parser; build_parser("bag"); '
            'print(sorted(m for m in ("numpy", "rclpy") if m in sys.modules))')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == '[]'


def _one_line_error(result):
    assert result.returncode == 2
    assert 'Traceback' not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('rip bag: error: '), result.stderr
    return lines[0]


@pytest.fixture
def damaged(tmp_path):
    """Paths of: a missing bag, an empty file, a non-MCAP file, a truncated recording, and a
    directory without an .mcap file."""
    (tmp_path / 'empty.mcap').write_bytes(b'')
    (tmp_path / 'notes.mcap').write_text('these are my lab notes, not a bag\n')
    cut = tmp_path / 'cut'
    cut.mkdir()
    data = (FIXTURE / 'small_run_0.mcap').read_bytes()
    (cut / 'cut_0.mcap').write_bytes(data[:len(data) * 2 // 3])
    (tmp_path / 'nothing').mkdir()
    return tmp_path


@pytest.mark.parametrize('name, says', [
    ('missing', 'no such bag'),
    ('empty.mcap', 'is empty (0 bytes)'),
    ('notes.mcap', 'is not an MCAP file'),
    ('cut', 'is truncated'),
    ('nothing', 'holds no .mcap file'),
])
def test_info_on_bad_input_is_one_clear_line(damaged, name, says):
    line = _one_line_error(rip('bag', 'info', str(damaged / name)))
    assert says in line


def test_truncated_bag_says_what_recover_keeps_and_recover_does_it(damaged):
    line = _one_line_error(rip('bag', 'info', str(damaged / 'cut')))
    assert 'recoverable with `rip bag recover' in line and 'messages in' in line
    recovered = rip('bag', 'recover', str(damaged / 'cut'))
    assert recovered.returncode == 0, recovered.stderr
    assert 'kept:' in recovered.stdout and 'dropped:' in recovered.stdout
    info = rip('bag', 'info', str(damaged / 'cut'))
    assert info.returncode == 0, info.stderr
    counts = three_reader_counts(damaged / 'cut', damaged / 'cut' / 'cut_0.mcap')
    assert counts[0] == counts[1] == counts[2] and counts[0]['/rip/joint_states'] > 0
    again = rip('bag', 'recover', str(damaged / 'cut' / 'cut_0.mcap'))
    assert again.returncode == 0 and 'nothing to recover' in again.stdout


@pytest.mark.parametrize('name', ['missing', 'empty.mcap', 'notes.mcap'])
def test_recover_refuses_what_is_not_a_recording(damaged, name):
    _one_line_error(rip('bag', 'recover', str(damaged / name)))


def test_play_of_a_bad_bag_is_one_clear_line(damaged):
    _one_line_error(rip('bag', 'play', str(damaged / 'notes.mcap')))


def test_recover_leaves_a_complete_bag_alone(tmp_path):
    shutil.copytree(FIXTURE, tmp_path / 'small_run')
    before = (tmp_path / 'small_run' / 'small_run_0.mcap').read_bytes()
    result = rip('bag', 'recover', str(tmp_path / 'small_run'))
    assert result.returncode == 0 and 'nothing to recover' in result.stdout
    assert (tmp_path / 'small_run' / 'small_run_0.mcap').read_bytes() == before
