# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Names of parameters in the view: NODE.PARAM, as `rip launch --set NODE.PARAM=VALUE`.

Only the controller and the reference are tunable from the view. The plant's model, the
driver's safety limits and the live node itself are not offered: a browser tab is no place
to change a torque limit. Every value goes through the node's standard parameter service,
so its descriptor range and on-set callback decide, exactly as for `rip param set`.
"""

from __future__ import annotations

from rip_live.errors import UnknownParameterName
from rip_msgs.names import CONTROLLER_NODE, REFERENCE_NODE

TUNABLE_NODES = (CONTROLLER_NODE, REFERENCE_NODE)


def view_name(node: str, param: str) -> str:
    return f'{node}.{param}'


def split_name(name: str) -> tuple[str, str]:
    """
    Split a view name: 'controller.k3' -> ('controller', 'k3').

    Parameter names may hold dots themselves ('controller.model.P5' -> ('controller',
    'model.P5')).
    """
    node, sep, param = name.partition('.')
    if not sep or not param or node not in TUNABLE_NODES:
        raise UnknownParameterName(f'{name!r} is not NODE.PARAM of a tunable node '
                                   f'({", ".join(TUNABLE_NODES)})')
    return node, param


def group_by_node(names: list[str]) -> dict[str, list[str]]:
    """{node: [param, ...]} for view names; unknown names are left out."""
    out: dict[str, list[str]] = {}
    for name in names:
        try:
            node, param = split_name(name)
        except UnknownParameterName:
            continue
        out.setdefault(node, []).append(param)
    return out
