# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The reference's generated blocks, and the parameter tables they are written from.

Every node's table comes from `param` fields (rip_core.params.specs); the reference's
parameter tables, topics, services and exit codes are what rip_bringup.reference_pages
writes from the code (the test fails when they are not current); the framework and the
cores that describe their fields import no rclpy.
"""

import ast
import importlib
import math
import re
import subprocess
import sys
from dataclasses import dataclass, fields
from pathlib import Path

import pytest

from rip_bringup import exit_codes, reference_pages
from rip_bringup.registry import NODES
from rip_controller.gains import ControllerParams
from rip_core.params import param, specs
from rip_model.params import PlantParams
from rip_msgs import names

ROOT = Path(__file__).resolve().parent.parent
TABLES = next(b for b in reference_pages.BLOCKS if b.name == 'parameter tables')
PAGE = ROOT / TABLES.page


def test_every_generated_block_is_current():
    assert reference_pages.stale_pages(ROOT, write=False) == [], (
        'run python -m rip_bringup.reference_pages')


def _endpoints():
    """(type name, names.X, file:line) of every publisher, subscription and service in src/
    made with a names.X topic."""
    made = ('create_publisher', 'create_subscription', 'create_service')
    for path in (ROOT / 'src').rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if (isinstance(node, ast.Call) and getattr(node.func, 'attr', '') in made
                    and len(node.args) >= 2 and isinstance(node.args[1], ast.Attribute)
                    and getattr(node.args[1].value, 'id', '') == 'names'
                    and isinstance(node.args[0], ast.Name)):
                yield node.args[0].id, node.args[1].attr, f'{path.name}:{node.lineno}'


def test_every_topic_and_service_the_nodes_make_is_in_the_catalogue_with_its_type():
    catalogue = {i.name: i.type.split(',')[0].split('/')[-1]
                 for i in (*names.TOPICS, *names.SERVICES)}
    found = list(_endpoints())
    assert len(found) > 20
    wrong = [(where, attr, kind, catalogue.get(getattr(names, attr)))
             for kind, attr, where in found
             if catalogue.get(getattr(names, attr)) != kind.replace('ClockMsg', 'Clock')]
    assert wrong == []


def test_every_verb_that_returns_not_met_is_in_the_exit_code_table():
    calls = set()
    for path in (ROOT / 'src').rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if (isinstance(node, ast.Call) and getattr(node.func, 'id', '') == 'not_met'):
                calls.add(node.args[0].value)
    assert calls == set(exit_codes.NOT_MET_WHEN)
    with pytest.raises(KeyError):
        exit_codes.not_met('launch')


def _readme_rows(node: str) -> dict[str, list[str]]:
    """{name: cells} of one node's table in the parameter reference."""
    block = PAGE.read_text(encoding='utf-8').split(TABLES.begin, 1)[1]
    block = block.split(TABLES.end, 1)[0]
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


def test_the_generator_refuses_a_page_without_markers_and_check_reports_a_stale_block(
        tmp_path):
    with pytest.raises(reference_pages.InputFileError):
        TABLES.rewrite('no markers here')
    for page in {b.page for b in reference_pages.BLOCKS}:
        (tmp_path / page).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / page).write_text(''.join(
            f'{b.begin}\nSTALE\n{b.end}\ntail\n' for b in reference_pages.BLOCKS if b.page == page))
    assert reference_pages.main(['--check', '--root', str(tmp_path)]) == 1
    assert reference_pages.main(['--root', str(tmp_path)]) == 0
    assert reference_pages.main(['--check', '--root', str(tmp_path)]) == 0
    text = (tmp_path / TABLES.page).read_text()
    assert text.endswith('tail\n') and '| `k3` | 18 |' in text and 'STALE' not in text
    (tmp_path / TABLES.page).unlink()
    assert reference_pages.main(['--check', '--root', str(tmp_path)]) == 2


def test_the_framework_and_the_described_cores_import_no_rclpy():
    blocked = ('rclpy', 'rcl_interfaces')
    code = ('import sys\n'
            + ''.join(f'sys.modules[{m!r}] = None\n' for m in blocked)
            + 'import rip_core.params, rip_model.params, rip_sim.sensors, rip_controller.gains\n'
            'import rip_controller.reference, rip_model.motor, rip_driver.safety\n'
            'import rip_ident.experiment\n'
            'from rip_core.params import specs, markdown_table\n'
            'from rip_controller.gains import ControllerParams\n'
            'print(len(markdown_table(specs(ControllerParams))) > 0)\n')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert (result.returncode, result.stdout.strip()) == (0, 'True'), result.stderr
