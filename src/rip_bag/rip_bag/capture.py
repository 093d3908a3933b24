# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Capture: raw subscriptions drained through one wait set - the recorder's hot path.

Why not an executor: at 1 kHz per topic the per-message cost decides the recorder's CPU
share. The SingleThreadedExecutor costs several times the CPU per message of this loop
(benchmarks/bag_record.py); the EventsExecutor fails (SystemError) on callbacks that
take the message info - and the message info is what gives the receive and source
timestamps and the publication sequence number (for loss detection). This loop waits on
all subscriptions at once and, per wake-up, takes every message queued (up to MAX_BATCH) on
every ready subscription, as serialized bytes with their info:

    info = {'source_timestamp': ns, 'received_timestamp': ns,
            'publication_sequence_number': int, 'reception_sequence_number': int | None}

Wake-ups are at least BATCH_NS apart, so messages arriving together are taken together
(less CPU than waking per message). Timestamps are the middleware's, so this
delay changes no recorded time; the subscriptions' queues (rip_bag.qos.RECORD_DEPTH) hold
far more than BATCH_NS of messages.

The subscriptions are created directly on the node's handle (as Node.create_subscription
does) but not registered with the node, so an executor spinning the same node for its
services never takes their messages. The wait set also holds a guard condition, so wake()
(from another thread: the recorder node stopping) ends a wait at once.
"""

from __future__ import annotations

import time
from typing import Callable

from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.type_support import check_is_valid_msg_type

Sink = Callable[[bytes, dict], None]
BATCH_NS = 5_000_000   # at least this long between two wake-ups: fewer, fuller batches
MAX_BATCH = 1000       # messages taken from one subscription per poll, so timers still run


class Capture:
    """Raw subscriptions of one node; poll() waits and hands each message to its sink."""

    def __init__(self, node) -> None:
        self._node = node
        self._entries: list[tuple[object, type, Sink]] = []
        self._guard = GuardCondition(None, None, context=node.context)
        self._wait_set = None
        self._last_wake = 0

    def add(self, topic: str, msg_class: type, qos_profile, sink: Sink):
        """
        Subscribe to absolute `topic` with `qos_profile`; sink(cdr_bytes, info) per message.

        Returns the subscription handle (its get_publisher_count() is the matched count).
        """
        check_is_valid_msg_type(msg_class)   # loads the type support, as create_subscription does
        with self._node.handle:
            handle = _rclpy.Subscription(self._node.handle, msg_class, topic,
                                         qos_profile.get_c_qos_profile())
        self._entries.append((handle, msg_class, sink))
        self._wait_set = None
        return handle

    def poll(self, timeout_ns: int) -> None:
        """Wait up to timeout_ns for messages, then hand every queued one to its sink."""
        deadline = time.monotonic_ns() + max(0, timeout_ns)
        if self._wait_set is None:
            self._wait_set = _rclpy.WaitSet(len(self._entries), 1, 0, 0, 0, 0,
                                            self._node.context.handle)
        idle = min(self._last_wake + BATCH_NS, deadline) - time.monotonic_ns()
        if idle > 0:
            time.sleep(idle / 1e9)
        wait_set = self._wait_set
        wait_set.clear_entities()
        for handle, _, _ in self._entries:
            wait_set.add_subscription(handle)
        wait_set.add_guard_condition(self._guard.handle)
        wait_set.wait(max(0, deadline - time.monotonic_ns()))
        self._last_wake = time.monotonic_ns()
        ready = set(wait_set.get_ready_entities('subscription'))
        for handle, msg_class, sink in self._entries:
            if handle.pointer in ready:
                take = handle.take_message
                for _ in range(MAX_BATCH):
                    got = take(msg_class, True)
                    if got is None:
                        break
                    sink(*got)

    def wake(self) -> None:
        """End the poll() in progress (or the next one) now."""
        self._guard.trigger()

    def close(self) -> None:
        for handle, _, _ in self._entries:
            handle.destroy_when_not_in_use()
        self._entries.clear()
        self._wait_set = None
        self._guard.destroy()
