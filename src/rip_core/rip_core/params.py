# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Node parameters: described once on the parameter dataclasses, declared from that description.

A parameter is a field of one of the stack's parameter dataclasses (ControllerParams,
PlantParams, SensorParams, ReferenceParams, MotorParams, SafetyLimits, and each node's own
small dataclass for what belongs to the node alone), written with `param`:

    k3: float = param(18.0, 'decay rate of y, eqs. (20), (31)', '1/s', 0.0, 1000.0)

The field's metadata holds the meaning, the unit, the inclusive range and whether the
parameter is read-only (fixed at start by a params file or -p) or live (may be set while the
node runs). `specs(Cls)` turns the fields into the node's table {name: ParamSpec}, a nested
parameter dataclass giving dotted names (model.P1); `declare` declares a table with
ParameterDescriptors (description with the unit, range, read-only), so `ros2 param describe`,
`rip param list`, the checks of rip_bringup.paramcheck and the parameter reference
(`python -m rip_bringup.reference_pages`, from `markdown_table`) show the one description the
code enforces.

Typing: parameters are statically typed by their default. A whole number given for a float
parameter (`k3: 20` in a params file, `-p k3:=20`, `ros2 param set /rip/controller k3 20`:
YAML reads `20` as an integer) is widened to a double instead of being refused for its type,
and one given for a text parameter (`cpus: 1`) to its digits; anything else of the wrong
type is refused by rclpy with its "Wrong parameter type" reason.

Values a node receives at run time are checked twice: the descriptor range (rclpy refuses a
value out of range, NaN included), then the node's on-set callback, which only validates -
it builds the core's parameter object from the node's values with the change and returns
the core's reason on refusal (e.g. condition (18) of the controller). The node's post-set
callback applies an accepted set, building the same objects from the values now held.

The table and the reference rows need no rclpy; only `declare`, `values`, `accept`, `reject`
and the descriptors import it, so a core module can describe its fields with `param`.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from functools import partial
from typing import Mapping

META = 'rip_param'   # key of the field metadata `param` writes


@dataclass(frozen=True)
class Meta:
    """What a parameter field means: description, unit, inclusive range, mutability."""

    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    read_only: bool = False


def param(default, description: str, unit: str = '', low: float | None = None,
          high: float | None = None, *, read_only: bool = False):
    """Return a dataclass field with `default` that is also a ROS parameter (see Meta)."""
    return field(default=default,
                 metadata={META: Meta(description, unit, low, high, read_only)})


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter: default (fixes the type), meaning, range, mutability, unit."""

    default: bool | int | float | str | tuple
    description: str
    low: float | None = None     # inclusive range, None = unbounded
    high: float | None = None
    read_only: bool = False      # True: fixed at start (params file / -p), refused at run time
    unit: str = ''

    @property
    def text(self) -> str:
        """Return the description with its unit, as the node's descriptor carries it."""
        return f'{self.description} [{self.unit}]' if self.unit else self.description

    def descriptor(self):
        """Return the rcl_interfaces ParameterDescriptor of this parameter."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
        d = ParameterDescriptor(description=self.text, read_only=self.read_only)
        if self.low is None and self.high is None:
            return d
        if isinstance(self.default, bool):
            raise TypeError('a bool parameter has no range')
        if isinstance(self.default, int):
            d.integer_range = [IntegerRange(from_value=int(self.low), to_value=int(self.high),
                                            step=1)]
        else:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(-1e300 if self.low is None else self.low),
                to_value=float(1e300 if self.high is None else self.high), step=0.0)]
        return d


def specs(cls) -> dict[str, ParamSpec]:
    """
    {name: ParamSpec} of every `param` field of dataclass `cls`, in field order.

    A field whose default is itself a parameter dataclass contributes that class's fields as
    `name.field`: described as '<its description>: <the field's>', read-only when either is.
    """
    out = {}
    for f in fields(cls):
        meta = f.metadata.get(META)
        if meta is None:
            continue
        default = f.default if f.default is not MISSING else f.default_factory()
        name = f.name
        if is_dataclass(default):
            for sub, spec in specs(type(default)).items():
                out[f'{name}.{sub}'] = ParamSpec(
                    getattr(default, sub), f'{meta.description}: {spec.description}',
                    spec.low, spec.high, spec.read_only or meta.read_only, spec.unit)
            continue
        out[name] = ParamSpec(default, meta.description, meta.low, meta.high, meta.read_only,
                              meta.unit)
    return out


def names_of(cls) -> tuple[str, ...]:
    """Return the names of the `param` fields of `cls` (not flattened)."""
    return tuple(f.name for f in fields(cls) if META in f.metadata)


def markdown_table(table: Mapping[str, ParamSpec]) -> str:
    """Return the parameter reference's Markdown table of one node's parameters (one row each)."""
    rows = ['| name | default | unit | range | at run time | meaning |',
            '|---|---|---|---|---|---|']
    for name, s in table.items():
        rows.append(f'| `{name}` | {_show(s.default)} | {s.unit or "—"} | {_show_range(s)} | '
                    f'{"read-only" if s.read_only else "live"} | '
                    f'{_cell(s.description)} |')
    return '\n'.join(rows) + '\n'


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('<', '&lt;')


def _show(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        for turn, text in ((math.pi, 'π'), (2.0 * math.pi, '2π')):
            if abs(value) == turn:
                return ('-' if value < 0.0 else '') + text
        return f'{value:g}'
    if isinstance(value, tuple):
        return '[' + ', '.join(_show(v) for v in value) + ']'
    if isinstance(value, str):
        return f'`{value}`' if value else "''"
    return str(value)


def _show_range(s: ParamSpec) -> str:
    if s.low is None and s.high is None:
        return '—'
    return (f'{"−∞" if s.low is None else _show(s.low)} … '
            f'{"∞" if s.high is None else _show(s.high)}')


def declare(node, table: Mapping[str, ParamSpec]) -> dict[str, object]:
    """
    Declare every parameter of `table`.

    Returns {name: value} after the overrides of --params-file and -p. Tuples come back as
    tuples. A whole-number override of a float or text parameter is declared widened: rclpy
    has no public way to read the overrides before declaring, so they are read from the
    node's `_parameter_overrides` (read only, never changed) and the widened value is
    declared with ignore_override; every other parameter takes its override the usual way.
    """
    overrides = node._parameter_overrides
    widened = {p.name: p for p in _widen_integers(
        table, [overrides[n] for n in table if n in overrides]) if p.name in table}
    for name, s in table.items():
        default = list(s.default) if isinstance(s.default, tuple) else s.default
        own = name in widened and widened[name] is not overrides[name]
        node.declare_parameter(name, widened[name].value if own else default, s.descriptor(),
                               ignore_override=own)
    node.add_pre_set_parameters_callback(partial(_widen_integers, table))
    return values(node.get_parameters(list(table)))


def values(parameters) -> dict[str, object]:
    """{name: value} of a parameter list; arrays as tuples."""
    from rclpy.parameter import Parameter
    arrays = (Parameter.Type.DOUBLE_ARRAY, Parameter.Type.INTEGER_ARRAY,
              Parameter.Type.BOOL_ARRAY, Parameter.Type.STRING_ARRAY,
              Parameter.Type.BYTE_ARRAY)
    out = {}
    for p in parameters:
        v = p.value
        out[p.name] = tuple(v) if p.type_ in arrays else v
    return out


def accept():
    """Return the SetParametersResult of an accepted set."""
    from rcl_interfaces.msg import SetParametersResult
    return SetParametersResult(successful=True)


def reject(reason: object):
    """Return the SetParametersResult of a refused set, with `reason`."""
    from rcl_interfaces.msg import SetParametersResult
    return SetParametersResult(successful=False, reason=str(reason))


def _widen_integers(table: Mapping[str, ParamSpec], parameters: list) -> list:
    from rclpy.parameter import Parameter
    out = []
    for p in parameters:
        spec = table.get(p.name)
        if spec is not None and p.type_ is Parameter.Type.INTEGER:
            if isinstance(spec.default, float):
                p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
            elif isinstance(spec.default, str):   # `cpus: 1`: YAML reads a number
                p = Parameter(p.name, Parameter.Type.STRING, str(p.value))
        out.append(p)
    return out
