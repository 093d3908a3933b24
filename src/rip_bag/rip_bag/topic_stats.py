# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
TopicRecord: one recorded topic's channel and its loss, lateness and latency counters.

Per message (rip_bag.capture's sink): the bytes go to the bag with log_time = DDS receive
timestamp, publish_time = publisher's source timestamp (ns since the Unix epoch) and MCAP
sequence = publication sequence number mod 2**32; then the counters:
  lost  gaps in the publication sequence numbers while the topic has exactly one publisher
        (a reliable KEEP_LAST writer drops samples a stalled reader has not acknowledged;
        no message-lost event reaches rclpy for that). Topics with several publishers
        (/rosout) are not checked.
  late  messages received more than late_ns after they were published (latched topics
        excepted: the sample a late joiner gets is old by design); max latency too.
"""

from __future__ import annotations

import time


class TopicRecord:
    """One recorded topic: its channel and counters; on_message is the per-message sink."""

    __slots__ = ('name', 'channel', 'write', 'latched', 'late_ns', 'count_publishers',
                 'received', 'lost', 'late', 'max_latency_ns', 'last_seq', 'reported')

    def __init__(self, name: str, channel: int, write, latched: bool, late_ns: int,
                 count_publishers) -> None:
        self.name = name
        self.channel = channel
        self.write = write
        self.latched = latched
        self.late_ns = late_ns
        self.count_publishers = count_publishers
        self.received = self.lost = self.late = self.max_latency_ns = 0
        self.last_seq = 0
        self.reported = (0, 0)

    def on_message(self, data: bytes, info: dict) -> None:
        log_time = info['received_timestamp'] or time.time_ns()
        publish_time = info['source_timestamp']
        seq = info['publication_sequence_number'] or 0
        self.write(self.channel, data, log_time, publish_time, seq)
        self.received += 1
        if seq != self.last_seq + 1:
            self._sequence_jump(seq)
        self.last_seq = seq
        latency = log_time - publish_time
        if latency > self.max_latency_ns:
            self.max_latency_ns = latency
        if latency > self.late_ns and not self.latched:
            self.late += 1

    def _sequence_jump(self, seq: int) -> None:
        # First message, no sequence numbers, a restarted or an additional writer: no loss.
        if self.received > 1 and seq > self.last_seq + 1 and self.count_publishers(self.name) == 1:
            self.lost += seq - self.last_seq - 1

    def stats(self) -> dict:
        return {'received': self.received, 'lost': self.lost, 'late': self.late,
                'max_latency_ns': self.max_latency_ns}
