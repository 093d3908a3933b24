# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip param list|get|set|dump NODE [NAME [VALUE]]`: a running node's parameters.

Talks to the node's standard rcl_interfaces services (list_parameters, get_parameters,
set_parameters, describe_parameters) through rclpy's AsyncParameterClient, as `ros2 param`
does, so either tool works against the stack's nodes.

  list NODE              every parameter: name, type, description, [read-only]
  get NODE NAME          the value, as YAML
  set NODE NAME VALUE    VALUE is read as a YAML scalar like `ros2 param set` reads it
                         (20 integer, 20.0 double, true bool, sine string, [0.0, 1.0] array;
                         1e9, nan, inf are doubles: rip_bringup.assignments; the stack's
                         nodes widen an integer given for a double). For the stack's own
                         nodes the name, type and range are checked first against the
                         node's table (rip_bringup.paramcheck). A value the node refuses
                         prints the node's reason and exits with code 2.
  dump NODE              all values as ros__parameters YAML, usable with --params-file

NODE is a full node name (/rip/controller) or a name in the stack's namespace (controller).
"""

from __future__ import annotations

import argparse
import os

import yaml

from rip_bringup.assignments import parse_value
from rip_bringup.errors import RipToolError
from rip_bringup.inputs import timeout
from rip_bringup.paramcheck import (check_node_name, check_parameter, check_parameter_name,
                                    short_name)
from rip_msgs.names import qualified


class NodeNotFoundError(RipToolError):
    """No node of that name answers on the parameter services."""


class ParameterRefusedError(RipToolError):
    """The node refused a parameter value, or does not have the parameter."""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser('param', help="list, get, set or dump a running node's "
                              'parameters', description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--timeout', type=timeout, default=5.0, metavar='S',
                   help='how long to wait for the node and each answer (default 5 s)')
    verbs = p.add_subparsers(dest='verb', metavar='VERB')
    verbs.required = True
    for verb, extra, text in (('list', (), 'names, types and descriptions'),
                              ('get', ('name',), 'one value'),
                              ('set', ('name', 'value'), 'set one value'),
                              ('dump', (), 'all values as a params file')):
        v = verbs.add_parser(verb, help=text)
        v.add_argument('node', help='node name, e.g. controller or /rip/controller')
        for arg in extra:
            v.add_argument(arg)
    p.set_defaults(run=run)


def to_yaml(value) -> str:
    text = yaml.safe_dump(value, default_flow_style=True).strip()
    return text[:-4].strip() if text.endswith('\n...') else text


def nest(flat: dict[str, object]) -> dict:
    """{'model.P1': 1} -> {'model': {'P1': 1}}, the layout of `ros2 param dump`."""
    out: dict = {}
    for name in sorted(flat):
        *parents, leaf = name.split('.')
        level = out
        for part in parents:
            level = level.setdefault(part, {})
        level[leaf] = flat[name]
    return out


class _Session:
    """A private rclpy context with one node and a parameter client to `target`."""

    def __init__(self, target: str, timeout: float) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter_client import AsyncParameterClient
        from rclpy.signals import SignalHandlerOptions

        from rip_core import transport

        self.target, self.timeout = target, timeout
        self.context = rclpy.Context()
        transport.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f'rip_param_{os.getpid()}', context=self.context,
                                      start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.client = AsyncParameterClient(self.node, target)
        if not self.client.wait_for_services(timeout_sec=timeout):
            self.close()
            raise NodeNotFoundError(
                f'node {target} not found: no parameter services within {timeout:g} s (is it '
                'running, with the same ROS_DOMAIN_ID and discovery range?)')

    def call(self, future):
        self.executor.spin_until_future_complete(future, timeout_sec=self.timeout)
        if not future.done():
            raise NodeNotFoundError(f'node {self.target} did not answer within {self.timeout:g} s')
        return future.result()

    def names(self) -> list[str]:
        return sorted(self.call(self.client.list_parameters()).result.names)

    def values(self, names: list[str]) -> dict[str, object]:
        from rclpy.parameter import parameter_value_to_python
        from rcl_interfaces.msg import ParameterType

        answer = self.call(self.client.get_parameters(names))
        out = {}
        for name, value in zip(names, answer.values):
            if value.type == ParameterType.PARAMETER_NOT_SET:
                raise ParameterRefusedError(f'{self.target} has no parameter {name!r}')
            v = parameter_value_to_python(value)
            out[name] = list(v) if not isinstance(v, (bool, int, float, str)) else v
        return out

    def close(self) -> None:
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def set_value(target: str, name: str, text: str):
    """
    Return the value `rip param set TARGET NAME TEXT` sends.

    For one of the stack's nodes its own table decides, before the node is asked.
    """
    value = parse_value(text)
    ours = short_name(target)
    if ours is not None:
        value = check_parameter(ours, name, value, f'{target} {name}')
        value = list(value) if isinstance(value, tuple) else value
    return value


def run(args) -> int:
    from rclpy.parameter import Parameter

    target = qualified(check_node_name(args.node))
    name = check_parameter_name(args.name) if getattr(args, 'name', None) is not None else None
    value = set_value(target, name, args.value) if args.verb == 'set' else None
    session = _Session(target, args.timeout)
    try:
        if args.verb == 'list':
            names = session.names()
            descriptors = session.call(session.client.describe_parameters(names)).descriptors
            for name, d in zip(names, descriptors):
                kind = Parameter.Type(d.type).name.lower()
                flag = ' [read-only]' if d.read_only else ''
                print(f'{name}: {kind}{flag}' + (f' - {d.description}' if d.description else ''))
        elif args.verb == 'get':
            print(to_yaml(session.values([args.name])[args.name]))
        elif args.verb == 'set':
            result = session.call(session.client.set_parameters(
                [Parameter(args.name, value=value)])).results[0]
            if not result.successful:
                raise ParameterRefusedError(f'{target} refused {args.name} = {to_yaml(value)}: '
                                            f'{result.reason}')
            print(f'{args.name} = {to_yaml(value)}')
        else:
            flat = session.values(session.names())
            print(yaml.safe_dump({target: {'ros__parameters': nest(flat)}},
                                 default_flow_style=False, sort_keys=False), end='')
    finally:
        session.close()
    return 0
