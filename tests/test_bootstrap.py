"""scripts/bootstrap sourced in an interactive shell leaves that shell as it was.

Runs a real `bash -i`, as a user's terminal does; the venv exists already (scripts/test
made it), so sourcing only checks the install stamp.
"""

import subprocess
from pathlib import Path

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
