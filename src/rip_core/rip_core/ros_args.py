# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A node's parameter values as its command line gives them, read before rclpy starts.

What a process must apply before its middleware starts threads (rip_core.scheduling) is a
ROS parameter like any other, so it comes from `--ros-args` as rcl would give it to the node:
`-p NAME:=VALUE` / `--param`, `--params-file FILE`, and the node's name and namespace after
`-r __node:=` / `-r __ns:=` (also `NODE:__node:=`). Both kinds of source fill sections keyed
by a node pattern, as rcl's parser does: a `-p` writes into the section `/**`, a file into
its own keys, and a section already met keeps its place. The node then takes, section by
section in the order first met, every section whose pattern matches its fully qualified
name (`*` one name, `**` any number, a key with or without the leading `/`), later values
over earlier. So the node's own section wins over `/**` when it comes later in that order,
whichever source wrote last. tests/test_ros_args.py holds this to a real rclpy node.

No rclpy import: the module is read before rclpy is initialised.
"""

from __future__ import annotations

import re

import yaml

from rip_core.errors import RosArgsError

ROS_ARGS = '--ros-args'
END = '--'
WITH_VALUE = {'-r', '--remap', '-e', '--enclave', '--log-level', '--log-config-file',
              '--log-file-name', '-p', '--param', '--params-file'}
WILDCARD = '/**'


def ros_arguments(argv: list[str]) -> list[str]:
    """Return the arguments inside every `--ros-args ... [--]` block of `argv`, in order."""
    out, inside = [], False
    for arg in argv:
        if arg == ROS_ARGS:
            inside = True
        elif arg == END:
            inside = False
        elif inside:
            out.append(arg)
    return out


def node_name(argv: list[str], name: str, namespace: str) -> str:
    """Return the fully qualified name of node `name` in `namespace` after argv's remaps."""
    args = ros_arguments(argv)
    for flag, value in zip(args, args[1:]):
        if flag not in ('-r', '--remap') or ':=' not in value:
            continue
        rule, _, target = value.partition(':=')
        scope, _, key = rule.rpartition(':')
        if scope and scope != name:
            continue
        if key in ('__node', '__name'):
            name = target
        elif key == '__ns':
            namespace = target if target.startswith('/') else '/' + target
    return f'{namespace.rstrip("/")}/{name}'


def parameter_values(argv: list[str], fqn: str) -> dict[str, object]:
    """
    Return {dotted name: value} that argv gives node `fqn`, as the module doc says.

    Raises RosArgsError for a params file that cannot be read or is not a ROS params file.
    """
    sections: dict[str, dict[str, object]] = {}
    args = ros_arguments(argv)
    index = 0
    while index < len(args):
        flag = args[index]
        value = args[index + 1] if index + 1 < len(args) else None
        index += 2 if flag in WITH_VALUE else 1
        if value is None:
            continue
        if flag in ('-p', '--param') and ':=' in value:
            name, _, text = value.partition(':=')
            sections.setdefault(WILDCARD, {})[name] = yaml.safe_load(text)
        elif flag == '--params-file':
            for key, values in _params_file(value).items():
                sections.setdefault(key, {}).update(values)
    found: dict[str, object] = {}
    for key, values in sections.items():
        if _matches(key, fqn):
            found.update(values)
    return found


def _params_file(path: str) -> dict[str, dict[str, object]]:
    """Return {node pattern: {dotted name: value}} of a ros__parameters file, in file order."""
    try:
        with open(path, encoding='utf-8') as f:
            document = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as exc:
        raise RosArgsError(f'params file {path}: {exc}') from None
    if not isinstance(document, dict):
        raise RosArgsError(f'params file {path}: not a mapping of node names')
    out = {}
    for key, body in document.items():
        if not isinstance(body, dict) or not isinstance(body.get('ros__parameters'), dict):
            raise RosArgsError(f'params file {path}: {key!r} has no ros__parameters mapping')
        out[str(key)] = flatten(body['ros__parameters'])
    return out


def flatten(body: dict, prefix: str = '') -> dict[str, object]:
    """Return the nested mapping `body` of a ros__parameters section as {dotted name: value}."""
    out = {}
    for key, value in body.items():
        if isinstance(value, dict):
            out.update(flatten(value, f'{prefix}{key}.'))
        else:
            out[f'{prefix}{key}'] = value
    return out


def _matches(pattern: str, fqn: str) -> bool:
    """Say whether node pattern `pattern` (rcl's wildcards) names the node `fqn`."""
    tokens = pattern.lstrip('/').split('/')
    regex = ''
    for token in tokens:
        regex += '(/[^/]+)*' if token == '**' else '/' + re.escape(token).replace(r'\*', '[^/]*')
    return re.fullmatch(regex, fqn) is not None
