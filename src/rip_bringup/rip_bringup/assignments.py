# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The one parser of parameter values typed on a command line.

`--set` of every command (launch, scenario run and sweep, simulate, bag rerun), `rip ident`'s
`--motor` and `rip param set` (tests/test_assignments.py).

A value is read the way `ros2 param set` and a params file read it - a YAML scalar or list
(20 integer, 20.0 double, true bool, sine string, [0.0, 1.0] array) - except that a number
YAML 1.1 leaves as text (1e9, nan, inf) is a double, as the rcl params-file parser reads
it; non-finite numbers are refused later, where the parameter's range is known
(rip_bringup.paramcheck).
"""

from __future__ import annotations

import yaml

from rip_bringup.errors import UsageError


def parse_value(text: str):
    """Command-line text to bool, int, float, str or a list of those (module doc)."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        return text
    if value is None or isinstance(value, dict):
        return text
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def parse_assignments(items: list[str] | None, what: str = '--set') -> dict[str, object]:
    """['k3=20', 'type=sine'] -> {'k3': 20, 'type': 'sine'}; raises UsageError on a bad item."""
    result: dict[str, object] = {}
    for item in items or []:
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise UsageError(f'{what} expects NAME=VALUE, got {item!r}')
        result[name.strip()] = parse_value(value.strip())
    return result
