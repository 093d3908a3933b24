# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Per-topic CSV export: one file per topic, log_time_ns first, then the fields of its type.

  sensor_msgs/msg/JointState               stamp_ns, q1, q2 [rad], dq1, dq2 [rad/s], effort [N m]
  trajectory_msgs/msg/JointTrajectoryPoint time_ns, q_d [rad], dq_d [rad/s], ddq_d [rad/s^2]
  std_msgs/msg/Float64, std_msgs/msg/String data
  rcl_interfaces/msg/ParameterEvent        node, name, value (one row per parameter)
  rcl_interfaces/msg/Log                   level, name, msg
  any other type                           message (its text form)
File names: the topic without its leading slash, '/' -> '__', plus '.csv'.
"""

from __future__ import annotations

import csv
from pathlib import Path

from rip_bag.errors import BagError


def _joint_state(msg):
    from rip_msgs.convert import joint_state_to_tuple
    stamp, state, effort = joint_state_to_tuple(msg)
    return [[stamp, *state, effort]]


def _reference(msg):
    from rip_msgs.convert import reference_time_ns, reference_to_tuple
    return [[reference_time_ns(msg), *reference_to_tuple(msg)]]


def _parameter_event(msg):
    from rclpy.parameter import parameter_value_to_python
    return [[msg.node, p.name, parameter_value_to_python(p.value)]
            for p in (*msg.new_parameters, *msg.changed_parameters)]


# type: (header after log_time_ns, message -> rows)
FORMATS = {
    'sensor_msgs/msg/JointState': (('stamp_ns', 'q1', 'q2', 'dq1', 'dq2', 'effort'), _joint_state),
    'trajectory_msgs/msg/JointTrajectoryPoint': (('time_ns', 'q_d', 'dq_d', 'ddq_d'), _reference),
    'std_msgs/msg/Float64': (('data',), lambda m: [[m.data]]),
    'std_msgs/msg/String': (('data',), lambda m: [[m.data]]),
    'rcl_interfaces/msg/ParameterEvent': (('node', 'name', 'value'), _parameter_event),
    'rcl_interfaces/msg/Log': (('level', 'name', 'msg'), lambda m: [[m.level, m.name, m.msg]]),
}
_OTHER = (('message',), lambda m: [[str(m)]])


def csv_name(topic: str) -> str:
    return topic.lstrip('/').replace('/', '__') + '.csv'


class CsvExport:
    """Writes the messages handed to it (topic, log_ns, msg) into out_dir; a context manager."""

    def __init__(self, out_dir, topic_types: dict[str, str]) -> None:
        self.out_dir = Path(out_dir)
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagError(f'cannot create {self.out_dir}: {exc.strerror}') from None
        self._types = topic_types
        self._files: dict[str, tuple] = {}

    def __enter__(self) -> 'CsvExport':
        return self

    def __exit__(self, *exc) -> None:
        for handle, _, _ in self._files.values():
            handle.close()

    @property
    def paths(self) -> list[Path]:
        return [self.out_dir / csv_name(t) for t in self._files]

    def __call__(self, topic: str, log_ns: int, msg) -> None:
        if topic not in self._files:
            header, rows = FORMATS.get(self._types.get(topic, ''), _OTHER)
            handle = open(self.out_dir / csv_name(topic), 'w', newline='')
            writer = csv.writer(handle)
            writer.writerow(('log_time_ns', *header))
            self._files[topic] = (handle, writer, rows)
        _, writer, rows = self._files[topic]
        for row in rows(msg):
            writer.writerow((log_ns, *row))
