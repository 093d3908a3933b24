# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
What the view's channels carry besides the scene: JSON mirrors of the ROS messages.

Each channel has the ROS topic's absolute name and the ROS message's field names, so a
Foxglove message path such as `/rip/joint_states.position[1]` or `/rip/controller/y.data`
means the same in the live view and in a bag opened directly: one layout serves both
(layouts/rip.json); the /rip/joint_states channel is fed from the display copy of
joint_states (rip_core.display), whose every message is a joint_states sample as published,
and the seven /rip/controller/<d> channels from the display copy of the diagnostics, each
value as the Float64 of its own topic.
Schemas are JSON Schema, named after the ROS type they mirror; a float is a number or null
(NaN and the infinities, which JSON has not). Not mirrored: torque_cmd
(rip_live.live_node says why); the layout's commanded torque comes from a bag, the applied
one from joint_states' effort in both.
"""

from __future__ import annotations

import json

from rip_msgs import names

JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
FLOAT64_TYPE = 'std_msgs/msg/Float64'
STRING_TYPE = 'std_msgs/msg/String'
REFERENCE_TYPE = 'trajectory_msgs/msg/JointTrajectoryPoint'

_TIME = {'type': 'object', 'properties': {'sec': {'type': 'integer'},
                                          'nanosec': {'type': 'integer'}}}
# a float64 of ROS may be NaN or infinite, which JSON cannot carry: it goes out as null
# (the controller's y, e1, e2, F_hat and G_hat are NaN outside BALANCE)
_NUMBER = {'type': ['number', 'null']}
_NUMBERS = {'type': 'array', 'items': _NUMBER}

SCHEMAS = {
    JOINT_STATE_TYPE: {'type': 'object', 'properties': {
        'header': {'type': 'object', 'properties': {'stamp': _TIME,
                                                    'frame_id': {'type': 'string'}}},
        'name': {'type': 'array', 'items': {'type': 'string'}},
        'position': _NUMBERS, 'velocity': _NUMBERS, 'effort': _NUMBERS}},
    FLOAT64_TYPE: {'type': 'object', 'properties': {'data': _NUMBER}},
    STRING_TYPE: {'type': 'object', 'properties': {'data': {'type': 'string'}}},
    REFERENCE_TYPE: {'type': 'object', 'properties': {
        'positions': _NUMBERS, 'velocities': _NUMBERS, 'accelerations': _NUMBERS,
        'time_from_start': _TIME}},
}


def view_topics() -> dict[str, str]:
    """{absolute topic: mirrored ROS type} of every JSON channel of the view."""
    out = {names.qualified(names.JOINT_STATES): JOINT_STATE_TYPE,
           names.qualified(names.REFERENCE): REFERENCE_TYPE,
           names.qualified(names.MODE): STRING_TYPE}
    for d in names.DIAGNOSTICS:
        out[names.qualified(names.diagnostic_topic(d))] = FLOAT64_TYPE
    return out


def schema_bytes(ros_type: str) -> bytes:
    return json.dumps(SCHEMAS[ros_type]).encode()


def _time(ns: int) -> dict:
    return {'sec': ns // 1_000_000_000, 'nanosec': ns % 1_000_000_000}


def finite(value: float) -> float | None:
    """Return the value as the view's JSON carries it: None for NaN and the infinities."""
    value = float(value)
    return value if value == value and abs(value) != float('inf') else None


def joint_state(stamp_ns: int, state, effort: float) -> dict:
    return {'header': {'stamp': _time(stamp_ns), 'frame_id': ''},
            'name': list(names.JOINT_NAMES),
            'position': [finite(state[0]), finite(state[1])],
            'velocity': [finite(state[2]), finite(state[3])],
            'effort': [finite(effort), 0.0]}


def reference(time_ns: int, position: float, velocity: float, acceleration: float) -> dict:
    return {'positions': [finite(position)], 'velocities': [finite(velocity)],
            'accelerations': [finite(acceleration)], 'time_from_start': _time(time_ns)}


def scalar(value: float) -> dict:
    return {'data': finite(value)}


def text(value: str) -> dict:
    return {'data': str(value)}
