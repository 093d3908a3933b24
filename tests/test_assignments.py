# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The one value parser of the command line (rip_bringup.assignments) and its users.

A table of what each text means, then every command that takes NAME=VALUE (or `rip param
set`'s VALUE) fed the same texts through its own argument parsing: each gets the value the
parser gives, and each refuses a bad one with the same reason. All in-process, nothing
starts.
"""

import math

import pytest

from bag_checks import FIXTURE
from rip_bringup.assignments import parse_assignments, parse_value
from rip_bringup.bag import rerun_overrides
from rip_bringup.cli import build_parser
from rip_bringup.errors import UsageError
from rip_bringup.inputs import scenario_run_inputs
from rip_bringup.launch import plan
from rip_bringup.param import set_value
from rip_bringup.paramcheck import check_node_name
from rip_bringup.simulate import plant_params
from rip_bringup.sweep import plan_sweep
from rip_msgs.names import qualified

# text -> value: a YAML scalar or list as `ros2 param set` reads it, and a number YAML 1.1
# leaves as text (1e9, nan, inf) is a double, as the rcl params-file parser reads it
VALUES = [
    ('20', 20), ('-3', -3), ('0', 0),
    ('20.0', 20.0), ('2.5e-3', 0.0025), ('1e9', 1e9), ('-1E3', -1000.0), ('.5', 0.5),
    ('true', True), ('false', False), ('True', True),
    ('sine', 'sine'), ('10.0.0.1', '10.0.0.1'), ('', ''),
    ('[0.0, 1.5]', [0.0, 1.5]), ('[0, 3.1, 0, 0]', [0, 3.1, 0, 0]), ('[true, false]', [True, False]),
    ('[]', []),
    ('a: b', 'a: b'),          # a mapping is not a parameter value: kept as the text
    ('null', 'null'),          # nor is null
    ('[1, 2', '[1, 2'),        # broken YAML: the text
    ("'20'", 20.0),            # a quoted text that reads as a number is a double, as 1e9 is
]


@pytest.mark.parametrize('text, value', VALUES, ids=[t or 'empty' for t, _ in VALUES])
def test_a_value_means_what_the_table_says(text, value):
    parsed = parse_value(text)
    assert parsed == value and type(parsed) is type(value)
    if isinstance(value, list):
        assert [type(v) for v in parsed] == [type(v) for v in value]


@pytest.mark.parametrize('text, sign', [('nan', 0), ('.nan', 0), ('inf', 1), ('-inf', -1),
                                        ('.inf', 1)])
def test_non_finite_numbers_are_doubles(text, sign):
    value = parse_value(text)
    assert isinstance(value, float)
    assert math.isnan(value) if sign == 0 else value == sign * math.inf


def test_assignments_split_at_the_first_equals_sign_and_strip_blanks():
    assert parse_assignments([' k3 = 20 ', 'type=sine', 'address=a=b', 'k3=25']) == \
        {'k3': 25, 'type': 'sine', 'address': 'a=b'}   # the last of a repeated name wins
    assert parse_assignments(None) == {}
    for bad in ('k3', '=20', ' =20'):
        with pytest.raises(UsageError, match=f"--motor expects NAME=VALUE, got {bad!r}"):
            parse_assignments([bad], '--motor')


def _parse(*argv):
    return build_parser().parse_args(list(argv))


# Each command that reads the controller's k3 from the command line: text -> the value it
# takes (as typed, or as its check returns it).
COMMANDS = {
    'launch --set': lambda text: plan(_parse(
        'launch', 'sim', '--set', f'controller.k3={text}'))[2]['controller']['k3'],
    'scenario run --set': lambda text: scenario_run_inputs(_parse(
        'scenario', 'run', 'paper-case1', '--set', f'k3={text}'))['k3'],
    'scenario sweep --set': lambda text: plan_sweep(_parse(
        'scenario', 'sweep', 'paper-case1', '--set', f'k3={text}')).tasks[0].setup.controller.k3,
    'bag rerun --set': lambda text: rerun_overrides(_parse(
        'bag', 'rerun', str(FIXTURE), '--set', f'k3={text}').set)['k3'],
    'param set': lambda text: _param_set('controller', 'k3', text),
}


def _param_set(node, name, text):
    args = _parse('param', 'set', node, name, text)
    return set_value(qualified(check_node_name(args.node)), args.name, args.value)


@pytest.mark.parametrize('command', COMMANDS)
@pytest.mark.parametrize('text', ['25', '25.0', '2.5e1', '2.5E+1'])
def test_every_command_reads_a_number_with_the_one_parser(command, text):
    value = COMMANDS[command](text)
    assert value == parse_value(text) == 25.0
    assert isinstance(value, (int, float)) and not isinstance(value, bool)


@pytest.mark.parametrize('command', [c for c in COMMANDS if c != 'scenario sweep --set'])
@pytest.mark.parametrize('text, reason', [('nan', 'nan is not a finite number'),
                                          ('1e9', '1000000000.0 is out of range [0, 1000]'),
                                          ('large', 'is not a number'),
                                          ('true', 'is not a number')])
def test_every_checked_command_refuses_a_bad_value_for_the_same_reason(command, text, reason):
    with pytest.raises(UsageError, match=reason.replace('[', r'\[').replace(']', r'\]')):
        COMMANDS[command](text)


def test_simulate_reads_the_plant_parameters_with_the_one_parser():
    args = _parse('simulate', 'torque.csv', '--set', 'P1=6.2e-2', '--set', 'P5=1')
    params = plant_params(parse_assignments(args.set))
    assert (params.P1, params.P5) == (0.062, 1.0)
    with pytest.raises(UsageError, match='nan is not a finite number'):
        plant_params(parse_assignments(['P1=nan']))
