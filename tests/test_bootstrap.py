# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""scripts/bootstrap sourced in an interactive shell leaves that shell as it was.

Runs a real `bash -i`, as a user's terminal does; the venv exists already (scripts/test
made it), so sourcing only checks the install stamp.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from rip_core import kernel_cache

ROOT = Path(__file__).resolve().parent.parent


def _interactive(script: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(['bash', '-i', '-c', script], cwd=cwd, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)


def test_sourcing_keeps_the_shell_alive_its_options_and_its_directory(tmp_path):
    result = _interactive(f'source {ROOT}/scripts/bootstrap; false; echo alive; pwd; '
                          'echo "opts=$-"; set -o | grep -E "^(errexit|nounset|pipefail)"; '
                          'echo "unset=${NO_SUCH_VARIABLE_HERE}"; command -v rip', tmp_path)
    out = result.stdout.splitlines()
    assert result.returncode == 0, result.stderr
    assert out[0] == 'alive'
    assert out[1] == str(tmp_path)                       # the caller's directory
    assert 'e' not in out[2].split('=')[1] and 'u' not in out[2].split('=')[1]
    assert [line.split() for line in out[3:6]] == [['errexit', 'off'], ['nounset', 'off'],
                                                   ['pipefail', 'off']]
    assert out[6] == 'unset='
    assert out[7] == str(ROOT / '.venv' / 'bin' / 'rip')


def test_a_failed_installation_returns_instead_of_closing_the_shell(tmp_path):
    # A copy of the bootstrap next to a requirements file pip cannot satisfy offline.
    (tmp_path / 'scripts').mkdir()
    (tmp_path / 'src').mkdir()
    (tmp_path / 'scripts' / 'bootstrap').write_text((ROOT / 'scripts/bootstrap').read_text())
    (tmp_path / 'requirements.txt').write_text('this-is-not-a-valid requirement ===\n')
    (tmp_path / 'requirements-ros-tools.txt').write_text('')
    (tmp_path / '.venv' / 'bin').mkdir(parents=True)
    (tmp_path / '.venv' / 'bin' / 'python').symlink_to('/bin/false')
    result = _interactive(f'source {tmp_path}/scripts/bootstrap; echo "status=$?"; '
                          'echo alive; pwd', ROOT)
    assert result.returncode == 0
    assert result.stdout.splitlines() == ['status=1', 'alive', str(ROOT)]
    assert 'installation failed' in result.stderr


def test_rip_launch_fills_an_empty_kernel_cache_before_it_starts_the_nodes(tmp_path):
    """
    An edit of a kernel package starts a new, empty cache (rip_core.kernel_cache).

    The launch compiles first, in a process of its own and before it starts a node (it waits
    for it), so no node compiles while the loop runs (in real time under SCHED_FIFO that was
    a set recording nothing for 20 s).
    """
    # the cache's compiled functions without the marker: precompile loads them instead of
    # compiling (seconds, not half a minute) and still says so and leaves the marker
    subprocess.run([sys.executable, '-m', 'rip_controller.precompile'], check=True, timeout=300)
    cache = tmp_path / 'numba'
    # (numba writes a compiled file as <name>.tmp.<id> and renames it: another worker's
    # half-written file is left out)
    shutil.copytree(kernel_cache.cache_dir(), cache, ignore=shutil.ignore_patterns('*.tmp.*'))
    (cache / kernel_cache.FILLED_MARKER).unlink()
    env = {**os.environ, 'NUMBA_CACHE_DIR': str(cache),
           'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    run = subprocess.run([sys.executable, '-m', 'rip_bringup.cli', 'launch', 'sim',
                          '--lockstep', '--compose', '--duration', '1'], env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert f'[precompile] compiling the controller and simulation kernels into {cache}' in (
        run.stderr)
    assert (cache / kernel_cache.FILLED_MARKER).exists()
    assert 'in one process' in run.stdout and 'all nodes stopped cleanly' in run.stdout
