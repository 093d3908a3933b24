# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Every bad input from issue 10's list, as a user types it: one line on stderr naming the
file / option, the key and the reason, no traceback, exit code 2, nothing started, nothing
written. docs/reference/bad-inputs.md lists the same cases.

Each case runs the real `rip` command in a subprocess. None of them may reach ROS: the
checks happen before any node or rclpy context starts (a launch that got through would
print `[launch] started`).
"""

import os
from pathlib import Path

import pytest

from bag_checks import FIXTURE, rip

ROOT = Path(__file__).resolve().parent.parent

PARAM_FILES = {
    'list.yaml': b'- k3\n- 20\n',
    'broken.yaml': b'/rip/controller:\n  ros__parameters:\n    k3: [1,\n',
    'bytes.yaml': bytes(range(256)) * 4,
    'empty.yaml': b'',
    'string.yaml': b'just some text\n',
    'unknown.yaml': b'/rip/controller:\n  ros__parameters:\n    no_such_param: 3.0\n',
    'typo.yaml': b'/rip/controller:\n  ros__parameters:\n    k_3: 20.0\n',
    'range.yaml': b'/rip/controller:\n  ros__parameters:\n    k3: 1e9\n',
    'type.yaml': b'/rip/reference:\n  ros__parameters:\n    amplitude: large\n',
    'node.yaml': b'/rip/controler:\n  ros__parameters:\n    k3: 20.0\n',
    'experiment.yaml': b'/rip/experiment:\n  ros__parameters:\n    settle_tme: 1.5\n',
    'shape.yaml': b'/rip/controller:\n  k3: 20.0\n',
    'state.yaml': b'/rip/plant:\n  ros__parameters:\n    initial_state: [0.0, 3.1]\n',
    'twice.yaml': b'/rip/controller:\n  ros__parameters:\n    k3: 20.0\n    k3: 30.0\n',
    'triangle.yaml': b'/rip/reference:\n  ros__parameters:\n    type: triangle\n',
}
TORQUE_FILES = {
    'huge.csv': b'time,torque\n0,1e6\n0.01,1e6\n0.02,1e6\n',
    'long_step.csv': b'time,torque\n0,0\n1e12,0\n',
    'binary.csv': bytes(range(256)) * 4,
    'ok.csv': b'time,torque\n0,0\n0.01,0\n',
}

# (id, arguments with {tmp} for the case's directory, text the one line must contain)
CASES = [
    ('params: a YAML list', ['launch', 'sim', '--params', '{tmp}/list.yaml'],
     'list.yaml: expected a mapping of node names'),
    ('params: broken YAML', ['launch', 'sim', '--params', '{tmp}/broken.yaml'],
     'broken.yaml: not valid YAML at line 4'),
    ('params: random bytes', ['launch', 'sim', '--params', '{tmp}/bytes.yaml'],
     'bytes.yaml: not a text file'),
    ('params: empty file', ['launch', 'sim', '--params', '{tmp}/empty.yaml'],
     'empty.yaml: the file is empty'),
    ('params: a plain string', ['launch', 'sim', '--params', '{tmp}/string.yaml'],
     "string.yaml: expected a mapping of node names to {ros__parameters: {...}}, e.g. "
     "'/rip/controller:', got str"),
    ('params: unknown parameter', ['launch', 'sim', '--params', '{tmp}/unknown.yaml'],
     'unknown.yaml: /rip/controller: no_such_param: unknown parameter of /rip/controller'),
    ('params: a typo', ['launch', 'sim', '--params', '{tmp}/typo.yaml'],
     "k_3: unknown parameter of /rip/controller; did you mean 'k3'?"),
    ('params: out of range', ['launch', 'sim', '--params', '{tmp}/range.yaml'],
     'range.yaml: /rip/controller: k3: 1000000000.0 is out of range [0, 1000]'),
    ('params: wrong type', ['launch', 'sim', '--params', '{tmp}/type.yaml'],
     "type.yaml: /rip/reference: amplitude: 'large' is not a number"),
    ('params: unknown node', ['launch', 'sim', '--params', '{tmp}/node.yaml'],
     "/rip/controler: not a node of the stack"),
    ('params: no ros__parameters', ['launch', 'sim', '--params', '{tmp}/shape.yaml'],
     '/rip/controller: expected a mapping with ros__parameters'),
    ('params: wrong array length', ['launch', 'sim', '--params', '{tmp}/state.yaml'],
     'initial_state: [0.0, 3.1] has 2 elements, expected 4'),
    ('params: a key twice', ['launch', 'sim', '--params', '{tmp}/twice.yaml'],
     "twice.yaml: not valid YAML at line 4, column 5: 'k3' given twice (first at line 3)"),
    ('params: unknown reference type', ['launch', 'sim', '--params', '{tmp}/triangle.yaml'],
     'reference parameters rejected: type must be one of constant, sine, step, square'),
    ('params: missing file', ['launch', 'sim', '--params', '{tmp}/nowhere.yaml'],
     'nowhere.yaml not found'),
    ('launch --set unknown', ['launch', 'sim', '--set', 'controller.nosuch=1'],
     '--set controller.nosuch: unknown parameter of /rip/controller'),
    ('launch --set out of range', ['launch', 'sim', '--set', 'controller.k3=1e9'],
     '--set controller.k3: 1000000000.0 is out of range [0, 1000]'),
    ('launch --set condition (18)', ['launch', 'sim', '--set', 'controller.k2=0.5'],
     'violate condition (18)'),
    ('launch --set reference.frequency=0', ['launch', 'sim', '--set', 'reference.frequency=0'],
     'reference parameters rejected: frequency must be > 0 rad/s'),
    ('launch --set recorder unknown', ['launch', 'sim', '--record', '--set', 'recorder.depth=5'],
     '--set recorder.depth: unknown parameter of /rip/recorder'),
    ('launch --set live unknown', ['launch', 'sim', '--live', '--set', 'live.nosuch_param=1'],
     '--set live.nosuch_param: unknown parameter of /rip/live'),
    ('launch --set experiment typo', ['launch', 'sim', '--experiment', 'ident', '--set',
                                      'experiment.settle_tme=1.5'],
     "--set experiment.settle_tme: unknown parameter of /rip/experiment; did you mean "
     "'settle_time'?"),
    ('params: experiment typo', ['launch', 'sim', '--experiment', 'ident', '--params',
                                 '{tmp}/experiment.yaml'],
     "experiment.yaml: /rip/experiment: settle_tme: unknown parameter of /rip/experiment"),
    ('launch --set no node', ['launch', 'sim', '--set', 'controllr.k3=1'],
     "no node 'controllr' in this set"),
    ('launch --duration nan', ['launch', 'sim', '--duration', 'nan'],
     'argument --duration: expected a finite number'),
    ('launch --duration 1e9 lock-step', ['launch', 'sim', '--lockstep', '--duration', '1e9'],
     '--duration must be > 0 s and at most 3600 s'),
    ('launch --record into a file', ['launch', 'sim', '--record', '{tmp}/ok.csv/bag'],
     '--record'),
    ('bag rerun --set unknown', ['bag', 'rerun', str(FIXTURE), '--set', 'nosuch=1'],
     '--set nosuch: unknown parameter of /rip/controller'),
    ('bag rerun --set nan', ['bag', 'rerun', str(FIXTURE), '--set', 'k3=nan'],
     '--set k3: nan is not a finite number'),
    ('bag analyze --plot unwritable', ['bag', 'analyze', str(FIXTURE), '--plot',
                                        '{tmp}/ok.csv/figures'], '--plot'),
    ('bag analyze --csv on /proc', ['bag', 'analyze', str(FIXTURE), '--csv', '/proc/rip_csv'],
     '--csv /proc/rip_csv: cannot'),
    ('bag analyze --score-from inf', ['bag', 'analyze', str(FIXTURE), '--score-from', 'inf'],
     'argument --score-from: expected a finite number'),
    ('simulate torque 1e6', ['simulate', '{tmp}/huge.csv'],
     'the simulation diverged: non-finite state at t = 0.01 s'),
    ('simulate binary CSV', ['simulate', '{tmp}/binary.csv'], 'binary.csv: not a torque CSV'),
    ('simulate --out missing directory', ['simulate', '{tmp}/ok.csv', '--out',
                                          '{tmp}/missing/out.csv'], 'does not exist'),
    ('simulate time step 1e12 s', ['simulate', '{tmp}/long_step.csv'],
     '2 rows of 1e+12 s in RK4 steps of 0.001 s are 2e+15 steps'),
    ('simulate --dt 1e12', ['simulate', '{tmp}/ok.csv', '--dt', '1e12'],
     'argument --dt: must be <= 1'),
    ('simulate --set P1=nan', ['simulate', '{tmp}/ok.csv', '--set', 'P1=nan'],
     '--set P1: nan is not a finite number'),
    ('scenario --duration 1e9', ['scenario', 'run', 'paper-case1', '--duration', '1e9'],
     '--duration must be > 0 s and at most 3600 s'),
    ('scenario --plot unwritable', ['scenario', 'run', 'paper-case1', '--plot',
                                    '{tmp}/ok.csv/figures'], '--plot'),
    ('scenario --set k3=1e9', ['scenario', 'run', 'paper-case1', '--set', 'k3=1e9'],
     '--set k3: 1000000000.0 is out of range [0, 1000]'),
    ('scenario --set typo', ['scenario', 'run', 'paper-case1', '--set', 'amplitdue=0.3'],
     "did you mean 'amplitude'?"),
    ('param get "bad name!"', ['param', 'get', 'bad name!', 'k3'],
     "'bad name!' is not a valid node name"),
    ('param set k3 nan', ['param', 'set', 'controller', 'k3', 'nan'],
     '/rip/controller k3: nan is not a finite number'),
    ('param set typo', ['param', 'set', 'controller', 'K_F', '-5'],
     "unknown parameter of /rip/controller; did you mean 'K_f'?"),
    ('param --timeout -1', ['param', '--timeout', '-1', 'get', 'controller', 'k3'],
     'argument --timeout: must be > 0'),
]


@pytest.fixture
def inputs(tmp_path):
    for name, data in {**PARAM_FILES, **TORQUE_FILES}.items():
        (tmp_path / name).write_bytes(data)
    return tmp_path


@pytest.mark.parametrize('args, expected', [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_starts_nothing(inputs, args, expected):
    before = sorted(p.name for p in inputs.iterdir())
    result = rip(*[a.replace('{tmp}', str(inputs)) for a in args], timeout=120)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, (result.returncode, result.stderr[-2000:])
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr[-2000:]
    assert lines[0].startswith(f'rip {args[0]}'), lines[0]
    assert expected in lines[0], lines[0]
    assert '[launch] started' not in result.stdout and not result.stdout.strip()
    assert sorted(p.name for p in inputs.iterdir()) == before      # nothing written


def test_a_bad_simulation_leaves_an_existing_output_alone(inputs):
    out = inputs / 'results.csv'
    out.write_text('precious\n')
    result = rip('simulate', str(inputs / 'huge.csv'), '--out', str(out))
    assert result.returncode == 2 and out.read_text() == 'precious\n'


def test_scenario_run_exits_1_when_a_floor_is_not_met():
    result = rip('scenario', 'run', 'paper-case1', '--duration', '6', '--set', 'k3=0.1')
    assert result.returncode == 1, result.stderr
    assert 'NOT MET' in result.stdout


def test_the_shipped_params_files_pass_the_check():
    from rip_bringup.launch import params_dir
    from rip_bringup.paramcheck import load_params_file
    paths = sorted(params_dir().glob('*.yaml'))
    assert {p.name for p in paths} >= {'sim.yaml', 'rig.yaml', 'paper_rig.yaml'}
    for path in paths:   # the check raises on a file a node would refuse
        values = load_params_file(path, ['plant', 'driver', 'reference', 'controller'])
        assert set(values) <= {'plant', 'driver', 'reference', 'controller'}, path


def test_wildcard_section_applies_to_the_nodes_that_have_the_parameter(tmp_path):
    from rip_bringup.paramcheck import load_params_file
    path = tmp_path / 'all.yaml'
    path.write_text('/**:\n  ros__parameters:\n    use_sim_time: true\n    k3: 20\n')
    values = load_params_file(path, ['plant', 'reference', 'controller'])
    assert values['controller'] == {'use_sim_time': True, 'k3': 20.0}
    assert values['plant'] == {'use_sim_time': True}
