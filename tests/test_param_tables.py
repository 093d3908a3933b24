# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The parameter tables: one description per parameter, on the dataclass fields.

Every node's table comes from `param` fields (rip_core.params.specs); the reference's tables
are what rip_bringup.param_tables writes from them (the test fails when they are not
current); the framework and the cores that describe their fields import no rclpy.
"""

import importlib
import math
import re
import subprocess
import sys
from dataclasses import dataclass, fields
from pathlib import Path

import pytest

from rip_bringup import param_tables
from rip_bringup.registry import NODES
from rip_controller.gains import ControllerParams
from rip_core.params import param, specs
from rip_sim.params import PlantParams

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / param_tables.PAGE


def test_the_readme_tables_are_what_the_generator_writes():
    text = PAGE.read_text(encoding='utf-8')
    assert param_tables.rewrite(text) == text, (
        'the parameter reference tables are not current: run python -m rip_bringup.param_tables')


def _readme_rows(node: str) -> dict[str, list[str]]:
    """{name: cells} of one node's table in the parameter reference."""
    block = PAGE.read_text(encoding='utf-8').split(param_tables.BEGIN, 1)[1]
    block = block.split(param_tables.END, 1)[0]
    section = block.split(f'Node `{node}` ', 1)[1].split('\n\nNode `', 1)[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r'^\| `([\w.]+)` \| (.*) \|$', line)
        if m:
            rows[m.group(1)] = re.split(r'(?<!\\) \| ', m.group(2))
    return rows


@pytest.mark.parametrize('node', [e.name for e in NODES.values() if e.parameters])
def test_every_declared_parameter_has_one_readme_row_with_its_flag_and_unit(node):
    table = NODES[node].specs()
    rows = _readme_rows(node)
    assert list(rows) == list(table)
    for name, spec in table.items():
        default, unit, _, mutability, _ = rows[name]
        assert mutability == ('read-only' if spec.read_only else 'live'), name
        assert unit == (spec.unit or '—'), name
        if isinstance(spec.default, float) and abs(spec.default) not in (math.pi, 2 * math.pi):
            assert float(default) == spec.default, name


def test_the_controller_table_is_every_controller_field_with_its_default():
    table = importlib.import_module('rip_controller.controller_node').SPECS
    flat = ControllerParams().flat()
    assert {k: table[k].default for k in flat} == flat
    # the nominal model is the plant's own description, read-only in the controller
    plant = specs(PlantParams)
    for name, spec in plant.items():
        mine = table[f'model.{name}']
        assert mine.unit == spec.unit and mine.description.endswith(spec.description)
        assert mine.read_only and not spec.read_only


def test_specs_flatten_nested_fields_and_skip_plain_ones():
    @dataclass(frozen=True)
    class Inner:
        a: float = param(1.5, 'inner a', 'm', 0.0, 2.0)

    @dataclass(frozen=True)
    class Outer:
        b: int = param(3, 'outer b', '1', 0, 9, read_only=True)
        inner: Inner = param(Inner(), 'the inner part', read_only=True)
        plain: float = 0.0

    table = specs(Outer)
    assert list(table) == ['b', 'inner.a']
    assert table['inner.a'].description == 'the inner part: inner a'
    assert (table['inner.a'].low, table['inner.a'].high, table['inner.a'].read_only) == (
        0.0, 2.0, True)
    assert table['b'].text == 'outer b [1]'
    assert [f.name for f in fields(Outer)] == ['b', 'inner', 'plain']


def test_the_generator_refuses_a_readme_without_markers_and_check_reports_a_stale_table(
        tmp_path):
    with pytest.raises(param_tables.InputFileError):
        param_tables.rewrite('no markers here')
    stale = tmp_path / 'README.md'
    stale.write_text(f'head\n{param_tables.BEGIN}\nold\n{param_tables.END}\ntail\n')
    assert param_tables.main(['--check', str(stale)]) == 1
    assert param_tables.main([str(stale)]) == 0
    assert param_tables.main(['--check', str(stale)]) == 0
    text = stale.read_text()
    assert text.startswith('head\n') and text.endswith('tail\n') and '| `k3` | 18 |' in text


def test_the_framework_and_the_described_cores_import_no_rclpy():
    blocked = ('rclpy', 'rcl_interfaces')
    code = ('import sys\n'
            + ''.join(f'sys.modules[{m!r}] = None\n' for m in blocked)
            + 'import rip_core.params, rip_sim.params, rip_sim.sensors, rip_controller.gains\n'
            'import rip_controller.reference, rip_driver.motor, rip_driver.safety\n'
            'import rip_ident.experiment\n'
            'from rip_core.params import specs, markdown_table\n'
            'from rip_controller.gains import ControllerParams\n'
            'print(len(markdown_table(specs(ControllerParams))) > 0)\n')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert (result.returncode, result.stdout.strip()) == (0, 'True'), result.stderr
