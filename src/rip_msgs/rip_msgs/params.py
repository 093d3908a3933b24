"""
Node parameters from a table: declaration with descriptors, typing of a parameter set.

Every node of the stack describes its parameters as a table {name: ParamSpec}. `declare`
declares them all with a ParameterDescriptor (description with units, range, read-only),
so `ros2 param describe` and `rip param list` show the same facts the code enforces.

Typing: parameters are statically typed by their default. A whole number given for a float
parameter (`k3: 20` in a params file, `-p k3:=20`, `ros2 param set /rip/controller k3 20`:
YAML reads `20` as an integer) is widened to a double instead of being refused for its type;
anything else of the wrong type is refused by rclpy with its "Wrong parameter type" reason.

Values a node receives are checked twice: the descriptor range (rclpy refuses a value out
of range, NaN included), then the node's on-set callback, which builds the core's parameter
object and refuses with the core's reason (e.g. condition (18) of the controller).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Mapping

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.parameter import Parameter


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter: default (fixes the type), meaning with units, range, mutability."""

    default: bool | int | float | str | tuple
    description: str
    low: float | None = None     # inclusive range, None = unbounded
    high: float | None = None
    read_only: bool = False      # True: fixed at start (params file / -p), refused at run time

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(description=self.description, read_only=self.read_only)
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


def declare(node, specs: Mapping[str, ParamSpec]) -> dict[str, object]:
    """
    Declare every parameter of `specs`.

    Returns {name: value} after the overrides of --params-file and -p. Tuples come back as
    tuples.
    """
    overrides = node._parameter_overrides  # rclpy keeps --params-file / -p values here
    for p in _widen_integers(specs, [overrides[n] for n in specs if n in overrides]):
        overrides[p.name] = p
    node.declare_parameters('', [(name, list(s.default) if isinstance(s.default, tuple)
                                  else s.default, s.descriptor()) for name, s in specs.items()])
    node.add_pre_set_parameters_callback(partial(_widen_integers, specs))
    return values(node.get_parameters(list(specs)))


def values(parameters) -> dict[str, object]:
    """{name: value} of a parameter list; arrays as tuples."""
    out = {}
    for p in parameters:
        v = p.value
        out[p.name] = tuple(v) if p.type_ in _ARRAY_TYPES else v
    return out


def accept() -> SetParametersResult:
    return SetParametersResult(successful=True)


def reject(reason: object) -> SetParametersResult:
    return SetParametersResult(successful=False, reason=str(reason))


_ARRAY_TYPES = (Parameter.Type.DOUBLE_ARRAY, Parameter.Type.INTEGER_ARRAY,
                Parameter.Type.BOOL_ARRAY, Parameter.Type.STRING_ARRAY, Parameter.Type.BYTE_ARRAY)


def _widen_integers(specs: Mapping[str, ParamSpec],
                    parameters: list[Parameter]) -> list[Parameter]:
    out = []
    for p in parameters:
        spec = specs.get(p.name)
        if (spec is not None and isinstance(spec.default, float)
                and p.type_ is Parameter.Type.INTEGER):
            p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
        out.append(p)
    return out
