# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""`rip launch` and `rip param` without a graph: node sets, command lines, value parsing,
and the parameter tables the nodes declare."""

import argparse

import pytest
from rclpy.parameter import Parameter

from rip_bringup.errors import RipToolError
from rip_bringup.launch import (NODE_SETS, compose_command, node_command, params_dir, plan,
                                ros_value)
from rip_bringup.param import nest, parse_value, to_yaml
from rip_controller.controller_node import SPECS as CONTROLLER_SPECS
from rip_controller.gains import ControllerParams
from rip_controller.reference_node import SPECS as REFERENCE_SPECS
from rip_core.params import ParamSpec, _widen_integers
from rip_sim.plant_node import SPECS as PLANT_SPECS


def args(**kw):
    base = dict(set='sim', params=None, duration=None, lockstep=False, assignments=None,
                record=None, backend=None)
    base.update(kw)
    return argparse.Namespace(**base)


def test_lockstep_plan_makes_the_plant_the_clock_and_the_others_use_sim_time():
    nodes, params_file, parameters, node_args = plan(args(
        lockstep=True, duration=20.0, assignments=['controller.k3=20',
                                                   'plant.initial_state=[0.0, 0.1, 0, 0]']))
    assert [n.name for n in nodes] == ['plant', 'reference', 'controller']
    assert params_file == params_dir() / 'sim.yaml' and node_args == {}
    assert parameters['plant'] == {'lockstep': True, 'lockstep_subscribers': 1,
                                   'stop_time': 20.0, 'initial_state': [0.0, 0.1, 0, 0]}
    assert parameters['reference'] == {'use_sim_time': True}
    assert parameters['controller'] == {'use_sim_time': True, 'k3': 20}
    argv = node_command(nodes[2], params_file, parameters['controller'])
    assert argv[1:] == ['-m', 'rip_controller.controller_node', '--ros-args', '--params-file',
                        str(params_file), '-p', 'use_sim_time:=true', '-p', 'k3:=20']


def test_record_adds_the_recorder_and_lockstep_waits_for_it():
    nodes, params_file, parameters, node_args = plan(args(lockstep=True, record='/tmp/bags'))
    assert nodes[-1].module == 'rip_bag.recorder_node'
    assert parameters['plant']['lockstep_subscribers'] == 2
    argv = node_command(nodes[-1], params_file, parameters['recorder'], node_args['recorder'])
    assert argv[3:7] == ['-o', '/tmp/bags', '--subscribe-last', 'joint_states']
    required = argv[argv.index('--require') + 1:argv.index('--ros-args')]
    assert {'torque_cmd', 'reference', 'controller/mode'} <= set(required)
    # an experiment set requires only what its nodes publish (no reference, no controller)
    nodes, params_file, parameters, node_args = plan(args(lockstep=True, record='/tmp/bags',
                                                          experiment='ident'))
    argv = node_command(nodes[-1], params_file, parameters['recorder'], node_args['recorder'])
    assert argv[argv.index('--require') + 1:argv.index('--ros-args')] == ['torque_cmd',
                                                                           'ident/phase']


def test_compose_gives_each_node_its_own_parameters_in_one_command(tmp_path):
    import yaml
    nodes, params_file, parameters, _ = plan(args(lockstep=True, compose=True,
                                                  assignments=['controller.k3=20']))
    argv = compose_command(nodes, params_file, parameters, tmp_path)
    assert argv[1:6] == ['-m', 'rip_bringup.compose', 'rip_sim.plant_node',
                         'rip_controller.reference_node', 'rip_controller.controller_node']
    assert argv[6:] == ['--ros-args', '--params-file', str(params_file), '--params-file',
                        str(tmp_path / 'overrides.yaml')]
    overrides = yaml.safe_load((tmp_path / 'overrides.yaml').read_text())
    assert overrides == {f'/rip/{n}': {'ros__parameters': parameters[n]}
                         for n in ('plant', 'reference', 'controller')}
    assert overrides['/rip/controller']['ros__parameters'] == {'use_sim_time': True, 'k3': 20}
    _, _, parameters, _ = plan(args(compose=True))   # nothing to override: the set's file only
    assert compose_command(nodes, params_file, parameters, tmp_path)[6:] == [
        '--ros-args', '--params-file', str(params_file)]


def test_list_values_go_to_the_nodes_as_one_element_type():
    _, _, parameters, _ = plan(args(assignments=['plant.initial_state=[0, 3.1, 0, 0]']))
    assert ros_value(parameters['plant']['initial_state']) == '[0.0, 3.1, 0.0, 0.0]'


def test_rig_backend_goes_to_the_driver():
    nodes, params_file, parameters, _ = plan(args(set='rig', backend='sim'))
    assert [n.name for n in nodes] == ['driver', 'reference', 'controller']
    assert params_file == params_dir() / 'rig.yaml'
    assert parameters['driver'] == {'backend': 'sim', 'autostart': False}   # walked by the launch


@pytest.mark.parametrize('kw, message', [
    (dict(assignments=['k3=20']), 'NODE.PARAM=VALUE'),
    (dict(assignments=['driver.x=1']), "no node 'driver'"),
    (dict(duration=-1.0), '--duration must be > 0'),
    (dict(params='/nonexistent.yaml'), 'not found'),
    (dict(set='rig', lockstep=True), '--lockstep needs the simulated plant'),
    (dict(backend='sim'), 'the sim set has no DAQ'),
    (dict(set='rig', compose=True), '--compose composes the sim set'),
    (dict(experiment='ident', compose=True), 'an --experiment runs as processes'),
])
def test_bad_launch_arguments_are_usage_errors(kw, message):
    with pytest.raises(RipToolError, match=message):
        plan(args(**kw))


def test_every_set_has_its_params_file():
    for node_set in NODE_SETS.values():
        assert (params_dir() / node_set.params_file).is_file()


def test_param_values_are_read_like_ros2_param_set():
    assert [parse_value(t) for t in ('20', '20.0', 'true', 'sine', '[0.0, 1.5]', 'a: b')] == \
        [20, 20.0, True, 'sine', [0.0, 1.5], 'a: b']
    assert to_yaml(19.5) == '19.5' and to_yaml('sine') == 'sine'
    assert nest({'k3': 1.0, 'model.P1': 2.0}) == {'k3': 1.0, 'model': {'P1': 2.0}}


def test_integers_are_widened_only_for_float_parameters():
    specs = {'k3': ParamSpec(18.0, 'gain'), 'seed': ParamSpec(1, 'seed', 0, 10)}
    out = _widen_integers(specs, [Parameter('k3', value=20), Parameter('seed', value=3)])
    assert out[0].type_ is Parameter.Type.DOUBLE and out[0].value == 20.0
    assert out[1].type_ is Parameter.Type.INTEGER


def test_descriptors_carry_ranges_units_and_read_only():
    d = CONTROLLER_SPECS['hidden_neurons'].descriptor()
    assert d.read_only and d.integer_range[0].from_value == 1
    d = CONTROLLER_SPECS['k3'].descriptor()
    assert not d.read_only and '[1/s]' in d.description
    assert d.floating_point_range[0].from_value == 0.0
    assert all(spec.description for spec in
               (*CONTROLLER_SPECS.values(), *REFERENCE_SPECS.values(), *PLANT_SPECS.values()))


def test_the_controller_declares_every_controller_parameter_with_its_default():
    for name, value in ControllerParams().flat().items():
        assert CONTROLLER_SPECS[name].default == value
