"""src/ passes ROS's linters with ROS's settings, as `colcon test` would run them.

ament_flake8 with its own configuration (max-line-length 99, ROS's ignores) and ament_pep257
with its default 'ament' convention (docstring style wherever there is a docstring; missing
docstrings are not errors), both from the package registry, pinned in
requirements-ros-tools.txt and installed by scripts/bootstrap in .venv/ros-tools. The
failure lists every violation, file:line: code.
"""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TOOLS = ROOT / '.venv' / 'ros-tools' / 'bin'
# file:line[:column]: CODE as each tool reports it
VIOLATION = {'ament_flake8': re.compile(r'^(src/\S+?:\d+):\d+: ([A-Z]\d+ .*)$', re.M),
             'ament_pep257': re.compile(r'^(src/\S+?:\d+) .*?: (D\d+: .*)$', re.M)}


@pytest.mark.parametrize('tool', sorted(VIOLATION))
def test_src_passes_the_ros_linter(tool):
    assert (TOOLS / tool).is_file(), f'no {tool}: run scripts/bootstrap'
    result = subprocess.run([str(TOOLS / tool), 'src'], cwd=ROOT, capture_output=True,
                            text=True, timeout=120)
    output = result.stdout + result.stderr
    found = [f'{where}: {what}' for where, what in VIOLATION[tool].findall(output)]
    assert result.returncode == 0 and not found, (
        f'{tool}: {len(found)} violations\n' + '\n'.join(found)
        + ('' if found else output[-3000:]))
