# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Parameters checked before anything starts: params files, `--set`, `rip param set`.

The facts come from the nodes themselves: each node module's table of ParamSpec (type by
default value, inclusive range, the same descriptors the running node declares), plus the
parameters rclpy declares on every node (use_sim_time, ...). A check names the file or the
option, the node, the key and the reason in one line:

    my.yaml: /rip/controller: k3: 1000000000.0 is out of range [0, 1000]
    --set controller.k_3: unknown parameter of /rip/controller; did you mean 'k3'?

Params file shape (as rcl reads it): a mapping of node names (/rip/NAME, rip/NAME, or a
wildcard such as /** that applies to every node) to {ros__parameters: {name: value}},
nested mappings giving dotted names (model: {P1: ...} is model.P1). Types: a bool for a bool,
a whole number for an integer, any finite number for a double (a whole number is widened
as the nodes do), text for a string, a list of those for an array; a number YAML leaves as
text (1e9) counts as a double, as rcl reads it. A key given twice in one mapping is refused
(YAML loaders silently keep the last one, so one of the two values would be ignored).
"""

from __future__ import annotations

import difflib
import math
import re

import yaml

from rip_bringup.errors import InputFileError, UsageError
from rip_bringup.registry import NODES
from rip_core.ros_args import flatten
from rip_msgs import names

# Declared by rclpy on every node.
BUILTIN = {'use_sim_time': False, 'start_type_description_service': True}
NAME_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$')
NODE_RE = re.compile(r'^/?([A-Za-z_][A-Za-z0-9_]*/)*[A-Za-z_][A-Za-z0-9_]*$')


class ParameterCheckError(UsageError):
    """A parameter value or name that the node would refuse or ignore."""


def node_specs(node: str) -> dict:
    """{name: ParamSpec} of one of the stack's nodes (short name), builtins included."""
    from rip_core.params import ParamSpec
    return {**{k: ParamSpec(v, 'rclpy') for k, v in BUILTIN.items()}, **NODES[node].specs()}


def short_name(node: str) -> str | None:
    """'/rip/controller', 'rip/controller' or 'controller' -> 'controller'; None if not ours."""
    text = node.strip('/')
    prefix = names.NAMESPACE.strip('/') + '/'
    if text.startswith(prefix):
        text = text[len(prefix):]
    elif '/' in text:
        return None
    return text if text in NODES else None


def _range(spec) -> str:
    fmt = (lambda v: f'{v:g}') if not isinstance(spec.default, int) else str
    return (f'[{"-inf" if spec.low is None else fmt(spec.low)}, '
            f'{"inf" if spec.high is None else fmt(spec.high)}]')


def _kind(default) -> str:
    if isinstance(default, bool):
        return 'a bool (true or false)'
    if isinstance(default, int):
        return 'a whole number'
    if isinstance(default, float):
        return 'a number'
    if isinstance(default, str):
        return 'text'
    return f'a list of {len(default)} numbers' if default else 'a list'


def _number(value):
    """Return a finite int/float from a YAML value (a text number counts), else None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            return None
    return value if isinstance(value, (int, float)) else None


def check_value(spec, value):
    """`value` as the node would hold it (ints widened for a double); ValueError(reason)."""
    default = spec.default
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f'{value!r} is not {_kind(default)}')
        return value
    if isinstance(default, (int, float)):
        number = _number(value)
        if number is None or (isinstance(default, int) and not isinstance(number, int)):
            raise ValueError(f'{value!r} is not {_kind(default)}')
        if not math.isfinite(number):
            raise ValueError(f'{number!r} is not a finite number')
        if ((spec.low is not None and number < spec.low)
                or (spec.high is not None and number > spec.high)):
            raise ValueError(f'{number!r} is out of range {_range(spec)}')
        return float(number) if isinstance(default, float) else number
    if isinstance(default, str):
        if isinstance(value, int) and not isinstance(value, bool):
            return str(value)   # as the node widens it (rip_core.params)
        if not isinstance(value, str):
            raise ValueError(f'{value!r} is not {_kind(default)}')
        return value
    if not isinstance(value, (list, tuple)):
        raise ValueError(f'{value!r} is not {_kind(default)}')
    if default and len(value) != len(default):
        raise ValueError(f'{list(value)!r} has {len(value)} elements, expected {len(default)}')
    if default and isinstance(default[0], float):
        numbers = [_number(v) for v in value]
        if any(n is None or not math.isfinite(n) for n in numbers):
            raise ValueError(f'{list(value)!r} is not {_kind(default)} (finite)')
        return tuple(float(n) for n in numbers)
    return tuple(value)


def suggestion(name: str, known) -> str:
    """Return "; did you mean 'X'?" for the closest known name (same letters, other case first)."""
    known = list(known)
    close = ([k for k in known if k.lower() == name.lower()]
             or difflib.get_close_matches(name, known, n=1, cutoff=0.6))
    return f"; did you mean {close[0]!r}?" if close else ''


def check_parameter(node: str, name: str, value, where: str):
    """
    Return the checked value of `name` for our node `node` (short name).

    ParameterCheckError starting with `where` (the file or option) otherwise.
    """
    specs = node_specs(node)
    full = f'{names.NAMESPACE}/{node}'
    if name not in specs:
        raise ParameterCheckError(f'{where}: unknown parameter of {full}'
                                  + suggestion(name, specs))
    try:
        return check_value(specs[name], value)
    except ValueError as exc:
        raise ParameterCheckError(f'{where}: {exc}') from None


def load_params_file(path, nodes: list[str]) -> dict[str, dict[str, object]]:
    """
    {short node name: {parameter: checked value}} of a params file, for the set `nodes`.

    InputFileError naming the file, the key and the reason (module doc). Sections of our other
    nodes (e.g. the driver's in a file shared by both sets) are checked too.
    """
    try:
        raw = open(path, 'rb').read()
    except OSError as exc:
        raise InputFileError(f'cannot read params file {path}: {exc.strerror}') from None
    try:
        text = raw.decode('utf-8')
    except UnicodeDecodeError:
        raise InputFileError(f'{path}: not a text file (not UTF-8): expected ros__parameters '
                             'YAML') from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        raise InputFileError(f'{path}: not valid YAML{where}: {problem}') from None
    shape = "expected a mapping of node names to {ros__parameters: {...}}, e.g. '/rip/controller:'"
    if data is None:
        raise InputFileError(f'{path}: the file is empty; {shape}')
    if not isinstance(data, dict):
        raise InputFileError(f'{path}: {shape}, got {type(data).__name__} {_short(data)}')
    out: dict[str, dict[str, object]] = {}
    for key, section in data.items():
        key_text = str(key)
        wildcard = '*' in key_text
        node = short_name(key_text) if not wildcard else None
        if not wildcard and node is None:
            guess = suggestion(key_text.strip('/').rsplit('/', 1)[-1], NODES)
            raise InputFileError(f'{path}: {key_text}: not a node of the stack (known: '
                                 + ', '.join(f'{names.NAMESPACE}/{n}' for n in NODES)
                                 + f'){guess}')
        if not isinstance(section, dict) or 'ros__parameters' not in section:
            raise InputFileError(f'{path}: {key_text}: expected a mapping with ros__parameters, '
                                 f'got {_short(section)}')
        extra = [k for k in section if k != 'ros__parameters']
        if extra:
            raise InputFileError(f'{path}: {key_text}: unexpected key {extra[0]!r} beside '
                                 'ros__parameters')
        body = section['ros__parameters']
        if not isinstance(body, dict):
            raise InputFileError(f'{path}: {key_text}: ros__parameters must be a mapping of '
                                 f'names to values, got {_short(body)}')
        flat = flatten(body)
        targets = [n for n in nodes] if wildcard else [node]
        for name, value in flat.items():
            if wildcard:
                owners = [n for n in targets if name in node_specs(n)]
                if not owners:
                    known = set().union(*(node_specs(n) for n in targets))
                    raise InputFileError(f'{path}: {key_text}: {name}: no node of the set has '
                                         'this parameter' + suggestion(name, known))
            else:
                owners = [node]
            for owner in owners:
                try:
                    checked = check_parameter(owner, name, value, f'{path}: {key_text}: {name}')
                except ParameterCheckError as exc:
                    raise InputFileError(str(exc)) from None
                out.setdefault(owner, {})[name] = checked
    return out


class _UniqueKeyLoader(yaml.SafeLoader):
    """yaml.safe_load, but a mapping that repeats a key is an error at the repeat."""

    def construct_mapping(self, node, deep=False):
        self.flatten_mapping(node)
        first: dict = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                repeated = key in first
            except TypeError:          # an unhashable key: the base class says so
                break
            if repeated:
                raise yaml.constructor.ConstructorError(
                    None, None, f'{key!r} given twice (first at line {first[key]})',
                    key_node.start_mark)
            first[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                 _UniqueKeyLoader.construct_mapping)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + '...'


def check_controller_gains(values: dict[str, object], where: str) -> None:
    """Run the controller core's own checks (e.g. condition (18)) on a full set of values."""
    from rip_controller.errors import RipControllerError
    from rip_controller.gains import ControllerParams
    gains = set(ControllerParams().flat())
    try:
        ControllerParams().with_values(**{k: v for k, v in values.items() if k in gains})
    except (RipControllerError, TypeError, ValueError) as exc:
        raise ParameterCheckError(f'{where}: controller parameters rejected: {exc}') from None


def check_reference(values: dict[str, object], where: str) -> None:
    """
    Run the reference core's own checks (the trajectory type, frequency > 0, ...).

    The node applies them at start: a value inside the declared range can still be refused
    there.
    """
    from dataclasses import fields
    from rip_controller.errors import TrajectoryError
    from rip_controller.reference import ReferenceParams
    trajectory = {f.name for f in fields(ReferenceParams)}
    try:
        ReferenceParams(**{k: v for k, v in values.items() if k in trajectory})
    except TrajectoryError as exc:
        raise ParameterCheckError(f'{where}: reference parameters rejected: {exc}') from None


def check_loop_scheduling(values: dict[str, object], where: str) -> None:
    """Check a loop node's LoopScheduling values (its cpus), as its process does at start."""
    from rip_core.errors import SchedulingError
    from rip_core.params import specs
    from rip_core.scheduling import LoopScheduling
    table = specs(LoopScheduling)
    try:
        LoopScheduling.of({k: check_value(table[k], v) for k, v in values.items()
                           if k in table})
    except (SchedulingError, ValueError) as exc:
        raise ParameterCheckError(f'{where}: scheduling parameters rejected: {exc}') from None


# node -> the core check of its whole set of values, as the node makes it at start
CORE_CHECKS = {names.CONTROLLER_NODE: check_controller_gains,
               names.REFERENCE_NODE: check_reference}


def check_node_name(text: str) -> str:
    """
    Return a node name as `rip param` takes it (controller, /rip/controller).

    UsageError else.
    """
    if not NODE_RE.match(text):
        raise UsageError(f'{text!r} is not a valid node name (letters, digits and _ in '
                         "'/'-separated parts, not starting with a digit)")
    return text


def check_parameter_name(text: str) -> str:
    if not NAME_RE.match(text):
        raise UsageError(f'{text!r} is not a valid parameter name (letters, digits, _ and '
                         "'.')")
    return text


SCENARIO_NODES = (names.CONTROLLER_NODE, names.REFERENCE_NODE, names.PLANT_NODE)


def scenario_overrides(items: list[str] | None) -> dict[str, object]:
    """
    Check `rip scenario run --set KEY=VALUE` items as the nodes would.

    Each against the node that owns the name (controller, reference, plant incl. its sensor
    model).
    """
    from rip_bringup.assignments import parse_assignments
    out = {}
    for key, value in parse_assignments(items).items():
        owner = next((n for n in SCENARIO_NODES if key in node_specs(n)), None)
        if owner is None or key in BUILTIN:
            known = set().union(*(node_specs(n) for n in SCENARIO_NODES)) - set(BUILTIN)
            raise ParameterCheckError(f'--set {key}: not a controller, reference, plant or '
                                      'sensor parameter' + suggestion(key, known))
        out[key] = check_parameter(owner, key, value, f'--set {key}')
    return out
