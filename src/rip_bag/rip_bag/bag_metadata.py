# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rosbag2 bag metadata (metadata.yaml, version 9) and the per-topic facts it is made of.

metadata.yaml holds one mapping `rosbag2_bagfile_information`:

    version: 9
    storage_identifier: mcap
    duration: {nanoseconds: N}                  # last minus first message log time
    starting_time: {nanoseconds_since_epoch: T} # first message log time
    message_count: N
    topics_with_message_count:
      - topic_metadata: {name, type, serialization_format: cdr,
                         offered_qos_profiles: [<profile>, ...],   # see rip_bag.qos
                         type_description_hash: RIHS01_...}
        message_count: N
    compression_format: ''                      # MCAP compresses per chunk inside the file
    compression_mode: ''
    relative_file_paths: [NAME_0.mcap]
    files: [{path, starting_time, duration, message_count}]
    custom_data: {}
    ros_distro: jazzy

The same mapping, as YAML, is stored in the MCAP file itself as the metadata record
`rosbag2` / key `serialized_metadata` (as rosbag2's MCAP plugin does), so a lone .mcap file
carries it too. In MCAP, each channel carries `offered_qos_profiles` (YAML string) and
`topic_type_hash` in its metadata.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from rip_bag import qos

VERSION = 9
ROS_DISTRO = 'jazzy'
MCAP_PROFILE = 'ros2'
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
ROSBAG2_RECORD = 'rosbag2'
QOS_KEY = 'offered_qos_profiles'
TYPE_HASH_KEY = 'topic_type_hash'


@dataclass
class Topic:
    """One recorded topic: absolute name, type pkg/msg/Type, what its publishers offered."""

    name: str
    type: str
    offered_qos: list[dict] = field(default_factory=list)
    type_hash: str = ''
    message_count: int = 0

    def channel_metadata(self) -> dict[str, str]:
        """Return the MCAP channel metadata rosbag2 writes for this topic."""
        meta = {QOS_KEY: qos.dump(self.offered_qos)}
        if self.type_hash:
            meta[TYPE_HASH_KEY] = self.type_hash
        return meta

    @classmethod
    def from_channel(cls, topic: str, schema_name: str, metadata: dict[str, str],
                     message_count: int = 0) -> 'Topic':
        return cls(topic, schema_name, qos.load(metadata.get(QOS_KEY, '')),
                   metadata.get(TYPE_HASH_KEY, ''), message_count)


def build(relative_file: str, topics: list[Topic], start_ns: int, end_ns: int) -> dict:
    """Return the metadata.yaml mapping of a one-file bag whose messages span [start, end] ns."""
    count = sum(t.message_count for t in topics)
    start, duration = (start_ns, end_ns - start_ns) if count else (0, 0)
    return {'rosbag2_bagfile_information': {
        'version': VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [
            {'topic_metadata': {'name': t.name, 'type': t.type,
                                'serialization_format': MESSAGE_ENCODING,
                                'offered_qos_profiles': t.offered_qos,
                                'type_description_hash': t.type_hash},
             'message_count': t.message_count}
            for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [relative_file],
        'files': [{'path': relative_file,
                   'starting_time': {'nanoseconds_since_epoch': start},
                   'duration': {'nanoseconds': duration},
                   'message_count': count}],
        'custom_data': {},
        'ros_distro': ROS_DISTRO,
    }}


def serialized(info: dict) -> str:
    """Return the YAML text of `rosbag2_bagfile_information`, for the MCAP `rosbag2` record."""
    return yaml.safe_dump(info['rosbag2_bagfile_information'], sort_keys=False)


def write(path: Path, info: dict) -> None:
    """Write metadata.yaml atomically (a temporary file renamed over the target)."""
    tmp = path.with_name(path.name + '.tmp')
    with open(tmp, 'w') as handle:
        yaml.safe_dump(info, handle, sort_keys=False, default_flow_style=False)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)
