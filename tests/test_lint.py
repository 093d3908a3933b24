# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""src/ passes ROS's linters with ROS's settings, as `colcon test` would run them.

ament_flake8 with its own configuration (max-line-length 99, ROS's ignores) and ament_pep257
with its default 'ament' convention (docstring style wherever there is a docstring; missing
docstrings are not errors), both from the package registry, pinned in
requirements-ros-tools.txt and installed by scripts/bootstrap in .venv/ros-tools. The
failure lists every violation, file:line: code.

Every source file carries the licence as an SPDX header (REUSE's form) in its first lines:
after a shebang or an XML declaration, as a comment of its language.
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


LICENSE_ID = 'SPDX-License-Identifier: Apache-2.0'
COPYRIGHT = 'SPDX-FileCopyrightText: '
SOURCE_DIRS = ('src', 'tests', 'benchmarks', 'scripts', '.ci')
SKIP_PARTS = {'__pycache__', 'node_modules', '_build'}


def source_files() -> list[Path]:
    """The stack's code: Python, shell scripts, launch and profile XML, JavaScript."""
    out = []
    for top in SOURCE_DIRS:
        for path in sorted((ROOT / top).rglob('*')):
            parts = set(path.relative_to(ROOT).parts)
            if (not path.is_file() or parts & SKIP_PARTS
                    or any(p.endswith('.egg-info') for p in parts) or path.name == 'package.xml'):
                continue
            if (path.suffix in ('.py', '.sh', '.xml', '.mjs')
                    or (top in ('scripts', '.ci') and not path.suffix)):
                out.append(path)
    return out


def test_every_source_file_carries_the_spdx_header():
    files = source_files()
    assert len(files) > 200   # the walk found the tree
    missing = [str(path.relative_to(ROOT)) for path in files
               if not (LICENSE_ID in (head := '\n'.join(path.read_text().splitlines()[:4]))
                       and COPYRIGHT in head)]
    assert not missing, (f'{len(missing)} files without the licence header; add, after any '
                         f'shebang, "# {COPYRIGHT}2026 RIP stack maintainers" and "# '
                         f'{LICENSE_ID}" (or the same in an XML or // comment):\n'
                         + '\n'.join(missing))


# What a measured figure reads like: a share of a core, a load, a real-time factor, a p99.
MEASURED = re.compile(r'% of (a|one) core|load average|real-time factor (of|is|was) '
                      r'|\d ?× (faster|real time)|p99 (of|is|was) \d|\bmeasured (at|on) this',
                      re.IGNORECASE)


def test_no_measured_figure_in_the_code():
    """Docstrings and comments say what the code does; the results pages say how fast."""
    hits = [f'{path.relative_to(ROOT)}:{n}: {line.strip()}'
            for path in (ROOT / 'src').rglob('*.py')
            for n, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1)
            if MEASURED.search(line)]
    assert hits == [], 'figures belong on docs/results pages:\n' + '\n'.join(hits)
    assert MEASURED.search('# the three nodes use 36 % of a core')


def test_every_error_class_derives_from_the_one_root():
    """rip_msgs.errors.RipError is the root the CLI maps to one line and exit code 2."""
    import ast
    import importlib

    from rip_msgs.errors import RipError
    found = []
    for path in (ROOT / 'src').rglob('*.py'):
        if 'setup.py' == path.name:
            continue
        for node in ast.parse(path.read_text(encoding='utf-8')).body:
            if isinstance(node, ast.ClassDef) and node.name.endswith('Error'):
                module = '.'.join(path.relative_to(ROOT / 'src').with_suffix('').parts[1:])
                found.append(getattr(importlib.import_module(module), node.name))
    assert len(found) > 40
    assert [c.__qualname__ for c in found if not issubclass(c, RipError)] == []


def test_every_package_with_compiled_kernels_is_in_the_kernel_cache_digest():
    """numba checks a cached kernel against its own file only: rip_core.kernel_cache digests
    the source of every package that holds a kernel, so that an edit anywhere recompiles."""
    from rip_core.kernel_cache import KERNEL_PACKAGES
    with_kernels = {path.relative_to(ROOT / 'src').parts[0]
                    for path in (ROOT / 'src').rglob('*.py')
                    if re.search(r'^@njit', path.read_text(encoding='utf-8'), re.MULTILINE)}
    assert 'rip_model' in with_kernels
    assert with_kernels <= set(KERNEL_PACKAGES)
