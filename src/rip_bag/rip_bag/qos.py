# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
QoS in the rosbag2 `offered_qos_profiles` format, and the QoS rip records and plays with.

Format (rosbag2 metadata version 9; the MCAP channel metadata value is the same list as a
YAML string): a list with one entry per publisher seen when the topic was first recorded,

    - history: keep_last | keep_all | system_default | unknown
      depth: 0                            # DDS does not tell subscribers a writer's history
      reliability: reliable | best_effort | system_default | unknown
      durability: volatile | transient_local | system_default | unknown
      deadline: {sec: 9223372036, nsec: 854775807}      # INT64_MAX ns means infinite
      lifespan: {sec: ..., nsec: ...}
      liveliness: automatic | manual_by_topic | system_default | unknown
      liveliness_lease_duration: {sec: ..., nsec: ...}
      avoid_ros_namespace_conventions: false

Profiles are plain dicts here, so reading a bag needs no ROS; conversion from and to rclpy
QoSProfile happens at the recorder and the player (rclpy imported there on use).
"""

from __future__ import annotations

import yaml

from rip_bag.errors import CorruptBagError
from rip_bag.yamlio import load_yaml

RECORD_DEPTH = 1000   # recorder subscription queue: 1 s of a 1 kHz topic
PLAY_DEPTH = 100      # player publisher queue for volatile topics


def profile_to_dict(profile) -> dict:
    """Return an rclpy QoSProfile (e.g. TopicEndpointInfo.qos_profile) as rosbag2's dict."""
    entry: dict = {'history': profile.history.name.lower(), 'depth': int(profile.depth)}
    entry['reliability'] = profile.reliability.name.lower()
    entry['durability'] = profile.durability.name.lower()
    for name in ('deadline', 'lifespan'):
        entry[name] = _duration(getattr(profile, name).nanoseconds)
    entry['liveliness'] = profile.liveliness.name.lower()
    entry['liveliness_lease_duration'] = _duration(profile.liveliness_lease_duration.nanoseconds)
    entry['avoid_ros_namespace_conventions'] = bool(profile.avoid_ros_namespace_conventions)
    return entry


def _duration(ns: int) -> dict:
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def dump(profiles: list[dict]) -> str:
    """Return the YAML string stored as MCAP channel metadata `offered_qos_profiles`."""
    return yaml.safe_dump(profiles, sort_keys=False, default_flow_style=False) if profiles else ''


def load(text: str) -> list[dict]:
    """Profiles from an `offered_qos_profiles` YAML string ('' -> [])."""
    if not text.strip():
        return []
    try:
        profiles = load_yaml(text)
    except yaml.YAMLError as exc:
        raise CorruptBagError(f'offered_qos_profiles is not YAML: {exc}') from None
    if not isinstance(profiles, list) or not all(isinstance(p, dict) for p in profiles):
        raise CorruptBagError('offered_qos_profiles is not a list of QoS profiles')
    return profiles


def _all(profiles: list[dict], key: str, value: str) -> bool:
    return bool(profiles) and all(str(p.get(key, '')).lower() == value for p in profiles)


def summary(profiles: list[dict]) -> str:
    """'reliable transient_local' style: what the recorded publishers offered."""
    if not profiles:
        return 'unknown'
    words = []
    for key in ('reliability', 'durability'):
        values = sorted({str(p.get(key, 'unknown')).lower() for p in profiles})
        words.append('/'.join(values))
    return ' '.join(words)


def record_qos(profiles: list[dict]):
    """
    Return the subscription QoS that matches every offer (rosbag2's adaptation rule).

    Reliable only if every publisher is reliable (a reliable reader does not match a
    best-effort writer); transient_local only if every publisher is, so latched values are
    received on subscribe. KEEP_LAST RECORD_DEPTH so a busy moment loses nothing.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
        reliability=(ReliabilityPolicy.RELIABLE if _all(profiles, 'reliability', 'reliable')
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL
                    if _all(profiles, 'durability', 'transient_local')
                    else DurabilityPolicy.VOLATILE))


def play_qos(profiles: list[dict]):
    """
    Return the publisher QoS that replays a topic as it was offered.

    Reliable if any recorded publisher was reliable (a reliable writer serves both kinds of
    reader); transient_local with depth 1 (latched) if any was, else volatile with
    PLAY_DEPTH. Unknown offers (no publisher info) play reliable and volatile.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    best_effort = _all(profiles, 'reliability', 'best_effort')
    latched = any(str(p.get('durability', '')).lower() == 'transient_local' for p in profiles)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1 if latched else PLAY_DEPTH,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def is_latched(profiles: list[dict]) -> bool:
    """Return True if every recorded publisher offered transient_local (latched)."""
    return _all(profiles, 'durability', 'transient_local')
