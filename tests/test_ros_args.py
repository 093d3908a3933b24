# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""A node's parameters read from its command line before rclpy starts (rip_core.ros_args).

The reference is rclpy itself: for each command line, a real node built with it in a child
process reports the parameter values rcl gives it, and rip_core.ros_args must find the same
values without starting rclpy. The cases cover what launch files and `ros2 run` write:
`-p`, params files with the node's own key, `/**`, `*` and `**` patterns and keys without
the leading slash, several files and `-p` in either order, and the name and namespace
remaps of `ros2 launch`.
"""

import json
import subprocess
import sys

import pytest

from rip_core.errors import RosArgsError
from rip_core.ros_args import node_name, parameter_values

FILES = {
    'own': {'/rip/plant': {'a': 2}},
    'own_later': {'/**': {'a': 1}, '/rip/plant': {'a': 2, 'b': {'c': 'x'}}},
    'own_first': {'/rip/plant': {'a': 2}, '/**': {'a': 1}},
    'patterns': {'/rip/*': {'a': 3}, 'rip/plant': {'b': 4}, '/**/plant': {'c': 5},
                 '/*/plant': {'d': [1.5, 2.0]}, '/other/plant': {'a': 9}, 'plant': {'e': 1}},
    'other': {'/rip/controller': {'a': 7}},
}

CASES = [
    ['-p', 'a:=9'],
    ['-p', 'a:=9', '-p', 'a:=8', '-p', 'f:=[1, 2]', '-p', 's:=text'],
    ['--params-file', 'own'],
    ['--params-file', 'own', '-p', 'a:=9'],
    ['-p', 'a:=9', '--params-file', 'own'],
    ['--params-file', 'own_later', '-p', 'a:=9'],
    ['--params-file', 'own_first'],
    ['--params-file', 'own_first', '--params-file', 'own_later'],
    ['--params-file', 'patterns'],
    ['--params-file', 'other'],
    ['--params-file', 'patterns', '-r', '__ns:=/other'],
    ['-r', '__node:=renamed', '-r', '__ns:=/rip', '--params-file', 'own_later'],
    ['-r', 'plant:__node:=pl', '--params-file', 'patterns', '--log-level', 'warn'],
]

CHILD = '''
import json, sys
import rclpy
from rclpy.node import Node
rclpy.init(args=sys.argv)
node = Node('plant', namespace='/rip', automatically_declare_parameters_from_overrides=True)
print(json.dumps([node.get_fully_qualified_name(),
                  {k: p.value for k, p in node._parameter_overrides.items()}]))
'''


def command(case: list[str], tmp_path) -> list[str]:
    import yaml
    argv = []
    for arg in case:
        if arg in FILES:
            path = tmp_path / f'{arg}.yaml'
            path.write_text(yaml.safe_dump(
                {key: {'ros__parameters': body} for key, body in FILES[arg].items()},
                sort_keys=False))
            arg = str(path)
        argv.append(arg)
    return ['--ros-args', *argv]


@pytest.mark.parametrize('case', CASES, ids=[' '.join(c) for c in CASES])
def test_the_values_rcl_gives_the_node(case, tmp_path):
    argv = command(case, tmp_path)
    out = subprocess.run([sys.executable, '-c', CHILD, *argv], check=True,
                         capture_output=True, text=True, timeout=60).stdout
    fqn, given = json.loads(out.splitlines()[-1])
    assert node_name(argv, 'plant', '/rip') == fqn
    found = parameter_values(argv, fqn)
    found = {k: list(v) if isinstance(v, tuple) else v for k, v in found.items()}
    assert found == {k: v for k, v in given.items() if k != 'use_sim_time'}


def test_arguments_outside_ros_args_and_a_bad_file(tmp_path):
    assert parameter_values(['-p', 'a:=1', '--ros-args', '--', '-p', 'b:=2'], '/rip/plant') == {}
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/rip/plant: {a: 1}\n')
    with pytest.raises(RosArgsError, match='no ros__parameters'):
        parameter_values(['--ros-args', '--params-file', str(bad)], '/rip/plant')
    with pytest.raises(RosArgsError, match='params file'):
        parameter_values(['--ros-args', '--params-file', str(tmp_path / 'none.yaml')], '/x')
