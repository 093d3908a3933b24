# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A bag's loop topics read into a Recording: the run as the analysis core sees it.

One read of the loop topics as columns (BagReader.columns: per topic, in log-time order; the
graph's fixed-layout messages decoded with numpy, rip_msgs.cdr, any other by rclpy) makes a
Recording: the joint_states samples in log-time order, a sample whose stamp is not newer
than an earlier one - a lock-step resend - dropped (counted in Recording.resent), as the
controller node ignores it; the other loop topics as recorded; the nodes' parameters from
the bag's rip_params records.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

import numpy as np

from rip_bag.errors import MessageContentError
from rip_bag.yamlio import load_yaml
from rip_msgs import cdr, names
from rip_studies.recorded_run import ParameterChange, Recording

JOINT_STATES = names.qualified(names.JOINT_STATES)
TORQUE_CMD = names.qualified(names.TORQUE_CMD)
REFERENCE = names.qualified(names.REFERENCE)
MODE = names.qualified(names.MODE)
DIAGNOSTIC_TOPICS = {names.qualified(names.diagnostic_topic(d)): d for d in names.DIAGNOSTICS}
LOOP_TOPICS = (JOINT_STATES, TORQUE_CMD, REFERENCE, MODE, names.PARAMETER_EVENTS,
               *DIAGNOSTIC_TOPICS)


def flat_parameters(text: str) -> dict[str, dict[str, object]]:
    """`ros2 param dump` YAML -> {node: {dotted.name: value}}."""
    out = {}
    for node, body in (load_yaml(text) or {}).items():
        flat: dict[str, object] = {}

        def walk(prefix: str, value) -> None:
            if isinstance(value, dict):
                for k, v in value.items():
                    walk(f'{prefix}{k}.', v)
            else:
                flat[prefix[:-1]] = tuple(value) if isinstance(value, list) else value
        walk('', (body or {}).get('ros__parameters', {}))
        out[node] = flat
    return out


def read_recording(bag, progress=None, on_message=None) -> Recording:
    """
    Return the Recording of an open BagReader.

    `on_message(topic, log_ns, msg)` sees every message of the bag first (e.g. a CSV export),
    `progress(done, total)` as BagReader.raw.

    The loop topics are read as columns (BagReader.columns): the graph's fixed-layout
    messages decoded with numpy (rip_msgs.cdr), any other message by rclpy and rip_msgs.convert.
    """
    if on_message is not None:
        for raw, msg in bag.decoded(progress=progress):
            on_message(raw.topic, raw.log_time, msg)
        progress = None
    cols = bag.columns(LOOP_TOPICS, TOPIC_LAYOUTS, progress)
    js = _converted(bag, JOINT_STATES, cols[JOINT_STATES], _JOINT_STATE)
    refs = _converted(bag, REFERENCE, cols[REFERENCE], _REFERENCE)
    cmds = _converted(bag, TORQUE_CMD, cols[TORQUE_CMD], _DATA)
    modes = _converted(bag, MODE, cols[MODE], _DATA)
    events = _converted(bag, names.PARAMETER_EVENTS, cols[names.PARAMETER_EVENTS],
                        _PARAMETERS)
    changes = [ParameterChange(int(log_ns), node, values) for log_ns, node, values in zip(
        cols[names.PARAMETER_EVENTS].log_time, events['node'], events['values']) if values]
    params = {}
    for name, record in bag.metadata():
        if name == 'rip_params' and record.get('parameters'):
            for node, flat in flat_parameters(record['parameters']).items():
                params[node] = (int(record.get('time_ns', 0)), flat)
    stamps = js['stamp']
    newer = np.ones(len(stamps), dtype=bool)
    newer[1:] = stamps[1:] > np.maximum.accumulate(stamps)[:-1]
    diagnostics = {d: (cols[t].log_time, _converted(bag, t, cols[t], _DATA)['data'])
                   for t, d in DIAGNOSTIC_TOPICS.items()}
    return Recording(
        cols[JOINT_STATES].log_time[newer], stamps[newer],
        np.column_stack([js[q][newer] for q in ('q1', 'q2', 'dq1', 'dq2')]).reshape(-1, 4),
        js['effort'][newer], cols[REFERENCE].log_time, refs['time'],
        np.column_stack([refs[q] for q in ('q_d', 'dq_d', 'ddq_d')]).reshape(-1, 3),
        cols[TORQUE_CMD].log_time, cmds['data'], cols[MODE].log_time, list(modes['data']),
        diagnostics, changes, params, int(np.sum(~newer)), cols[TORQUE_CMD].publish_time,
        cols[MODE].publish_time)


# Per loop topic: the rip_msgs.cdr layout of its messages as the graph writes them (None: decoded
# by rclpy), and a _Conversion of its columns.
TOPIC_LAYOUTS = {JOINT_STATES: cdr.JOINT_STATE, REFERENCE: cdr.REFERENCE,
                 TORQUE_CMD: cdr.FLOAT64, MODE: cdr.STRING, names.PARAMETER_EVENTS: None,
                 **dict.fromkeys(DIAGNOSTIC_TOPICS, cdr.FLOAT64)}


class _Conversion(NamedTuple):
    columns: Callable[[dict, int], dict]   # (layout values, rows) -> {column: array}
    message: Callable[[object], dict]      # one ROS message -> {column: value}, the same


def _stamp_ns(values: dict[str, np.ndarray]) -> np.ndarray:
    return values['sec'].astype(np.int64) * 1_000_000_000 + values['nanosec']


def _joint_state_message(msg) -> dict:
    from rip_msgs.convert import joint_state_to_tuple
    stamp, (q1, q2, dq1, dq2), effort = joint_state_to_tuple(msg)
    return {'stamp': stamp, 'q1': q1, 'q2': q2, 'dq1': dq1, 'dq2': dq2, 'effort': effort}


def _reference_message(msg) -> dict:
    from rip_msgs.convert import reference_time_ns, reference_to_tuple
    q_d, dq_d, ddq_d = reference_to_tuple(msg)
    return {'time': reference_time_ns(msg), 'q_d': q_d, 'dq_d': dq_d, 'ddq_d': ddq_d}


def _parameter_message(msg) -> dict:
    from rclpy.parameter import parameter_value_to_python
    return {'node': msg.node, 'values': {p.name: parameter_value_to_python(p.value)
                                         for p in (*msg.new_parameters, *msg.changed_parameters)}}


def _objects(n: int) -> np.ndarray:
    return np.empty(n, dtype=object)


_JOINT_STATE = _Conversion(
    lambda v, n: {'stamp': _stamp_ns(v), 'q1': v['position0'], 'q2': v['position1'],
                  'dq1': v['velocity0'], 'dq2': v['velocity1'], 'effort': v['effort0']},
    _joint_state_message)
_REFERENCE = _Conversion(
    lambda v, n: {'time': _stamp_ns(v), 'q_d': v['position'], 'dq_d': v['velocity'],
                  'ddq_d': v['acceleration']},
    _reference_message)
_DATA = _Conversion(lambda v, n: {'data': v['data']}, lambda msg: {'data': msg.data})
_PARAMETERS = _Conversion(lambda v, n: {'node': _objects(n), 'values': _objects(n)},
                          _parameter_message)


def _converted(bag, topic: str, columns, convert: _Conversion) -> dict[str, np.ndarray]:
    """
    Return the columns of `topic` by `convert`, its rest decoded one by one by rclpy.

    A message without what the contract says (rip_msgs.convert) is one line naming it.
    """
    from rip_msgs.errors import ConversionError   # not via convert: no ROS message modules
    out = convert.columns(columns.values, len(columns.log_time))
    for row, (type_name, data) in columns.rest.items():
        log_ns = int(columns.log_time[row])
        msg = bag.deserialize(type_name, data, topic, log_ns)
        try:
            values = convert.message(msg)
        except (ConversionError, AttributeError) as exc:
            raise MessageContentError(f'{bag.paths.mcap}: the {type_name} message on {topic} '
                                      f'at {log_ns} ns is not usable ({exc})') from None
        for name, value in values.items():
            out[name][row] = value
    return out
