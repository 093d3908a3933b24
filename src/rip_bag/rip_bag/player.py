# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Player: republish a bag's messages with their recorded timing (`rip bag play`).

Timing: with first = log time of the first message played (at or after --start s from the
bag's start), message i is published at wall time t0 + (log_time_i - first) / rate, t0
being when playing starts. A message already due is published at once (no skipping).
Bytes: the recorded CDR bytes are published as they are (rclpy publishes bytes raw).
QoS: per topic from the recorded offered_qos_profiles (rip_bag.qos.play_qos): reliability
and durability as offered, latched topics latched.
Clock (--clock HZ): rosgraph_msgs/Clock on /clock at HZ with the bag time
first + (now - t0) * rate; a /clock recorded in the bag is then not replayed.
--loop plays the selection again and again; SIGINT/SIGTERM stop it between two messages.
Node: PlayerNode (names.PLAYER_NODE in /rip) runs in rip_core.runtime like every node of the
stack; its start() plays in a thread of its own, its `done` completes when the playing ends
(with the error, if any), its finish() stops the thread.
Display copies: when joint_states is played and the bag does not hold the display copy
(names.DISPLAY_JOINT_STATES, hidden, so a recorder of every topic leaves it out), the player
publishes one as the plant does (rip_core.display, at the default display_copy_rate, by the
recorded stamps, each copy right after its sample): what the live view reads
(`rip bag play BAG --live`). Likewise the copy of the diagnostics
(names.DISPLAY_DIAGNOSTICS), when joint_states and the seven controller/<d> are played and
the bag lacks it: the played diagnostics gathered into sets (DiagnosticSets: a set is
complete when each of the seven has had a message since the last set, and holds the newest
of each, as the bag analysis pairs them by log time), each set stamped with the last
joint_states sample played before it and published, right after the message that completes
it, when that stamp is due (rip_core.display.DisplayDecimator). The stamp is the sample of
the control step or a later one, as the recorder's receive times ordered them: the
diagnostics of step k follow its torque, and in lock-step sample k + 1 may be logged first.
Before the first message the player may wait (up to `wait_s`) until every topic has a
subscriber, and after the last one it waits (up to ACK_TIMEOUT_S) until reliable
subscribers acknowledged everything.
"""

from __future__ import annotations

import math
import threading
import time

from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from rip_bag import qos
from rip_bag.errors import BagError, UnknownTypeError
from rip_bag.msgdef import message_class
from rip_bag.reader import BagReader
from rip_core.display import DISPLAY_COPY_RATE, DisplayCopy
from rip_core.runtime import spin_node
from rip_msgs import cdr, convert, names
from rip_msgs.errors import ConversionError

ACK_TIMEOUT_S = 3.0
MATCH_SETTLE_S = 0.3
_MAX_SLEEP_S = 0.05   # longest single sleep, so a shutdown is seen quickly
# the recorded diagnostics: topic -> its place in names.DIAGNOSTICS
DIAGNOSTIC_INDEX = {names.qualified(names.diagnostic_topic(d)): i
                    for i, d in enumerate(names.DIAGNOSTICS)}


class Stopped(Exception):
    """The player was asked to stop (SIGINT/SIGTERM) while playing."""


class DiagnosticSets:
    """The played diagnostics, gathered into sets of the seven (see the module doc)."""

    def __init__(self) -> None:
        self.values = [math.nan] * len(names.DIAGNOSTICS)
        self._all = (1 << len(self.values)) - 1
        self._seen = 0   # bit i: DIAGNOSTICS[i] has had a message since the last set

    def add(self, index: int, value: float) -> tuple[float, ...] | None:
        """Take the value of DIAGNOSTICS[index]; return the set it completes, else None."""
        self.values[index] = value
        self._seen |= 1 << index
        if self._seen != self._all:
            return None
        self._seen = 0
        return tuple(self.values)


class Player:
    """Plays `topics` (all if None) of an open bag through `node`'s publishers."""

    def __init__(self, node, bag: BagReader, topics: list[str] | None = None,
                 rate: float = 1.0, start_s: float = 0.0, loop: bool = False,
                 clock_hz: float | None = None, stop: threading.Event | None = None) -> None:
        if not rate > 0:
            raise ValueError(f'rate must be > 0, got {rate}')
        self.node = node
        self.stop = stop or threading.Event()   # set: stop between two messages
        self.bag = bag
        self.rate = rate
        self.start_ns = bag.start_ns + int(start_s * 1e9)
        self.loop = loop
        self.log = node.get_logger()
        wanted = set(bag.topics) if topics is None else {names.qualified(t) for t in topics}
        missing = wanted - set(bag.topics)
        if missing:
            raise BagError(f'{bag.paths.mcap} has no topic {", ".join(sorted(missing))}')
        if clock_hz:
            wanted.discard(names.CLOCK)
        self.publishers = {}
        for name in sorted(wanted):
            topic = bag.topics[name]
            try:
                cls = message_class(topic.type)
            except UnknownTypeError as exc:
                self.log.warning(f'not playing {name}: {exc}')
                continue
            self.publishers[name] = node.create_publisher(cls, name,
                                                          qos.play_qos(topic.offered_qos))
        self.clock = node.create_publisher(Clock, names.CLOCK, 10) if clock_hz else None
        copy_rate = DISPLAY_COPY_RATE.default
        played = names.qualified(names.JOINT_STATES) in self.publishers
        # a copy is made unless the bag's own copy is among the topics played
        self.display = (DisplayCopy(node, copy_rate) if played and names.qualified(
            names.DISPLAY_JOINT_STATES) not in self.publishers else None)
        self.diagnostics = (DisplayCopy(node, copy_rate, Float64MultiArray,
                                        names.DISPLAY_DIAGNOSTICS)
                            if played and set(DIAGNOSTIC_INDEX) <= set(self.publishers)
                            and names.qualified(names.DISPLAY_DIAGNOSTICS) not in self.publishers
                            else None)
        # the joint_states topic when a copy needs its samples
        self.sampled = (names.qualified(names.JOINT_STATES)
                        if self.display or self.diagnostics else None)
        self._sets = DiagnosticSets()
        self._sample_ns: int | None = None   # the stamp of the last joint_states played
        self.clock_period_ns = int(1e9 / clock_hz) if clock_hz else 0
        self._next_clock = 0
        self.published = 0

    def wait_for_subscribers(self, timeout_s: float) -> bool:
        """
        Wait until every played topic has a subscriber, then MATCH_SETTLE_S more.

        The subscriber may see the match later than the publisher, and a volatile reader
        drops what was sent before. False on timeout.
        """
        deadline = time.monotonic() + timeout_s
        while any(p.get_subscription_count() == 0 for p in self.publishers.values()):
            if time.monotonic() > deadline or self.stop.is_set():
                return False
            time.sleep(0.01)
        time.sleep(MATCH_SETTLE_S)
        return True

    def run(self) -> int:
        """Play (again and again with loop) until done or stopped; messages published."""
        try:
            while True:
                self._play_once()
                if not self.loop:
                    break
        except Stopped:
            return self.published
        deadline = time.monotonic() + ACK_TIMEOUT_S
        for pub in self.publishers.values():
            pub.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
        return self.published

    def _play_once(self) -> None:
        t0 = time.monotonic_ns()
        self._next_clock = t0
        self._sets, self._sample_ns = DiagnosticSets(), None
        first = None
        for msg in self.bag.raw(list(self.publishers), self.start_ns):
            if first is None:
                first = msg.log_time
            self._wait_until(t0, first, msg.log_time)
            self.publishers[msg.topic].publish(msg.data)
            self.published += 1
            if msg.topic == self.sampled:
                self._sample(msg.data)
            elif self.diagnostics is not None and msg.topic in DIAGNOSTIC_INDEX:
                self._diagnostic(DIAGNOSTIC_INDEX[msg.topic], msg.data)

    def _sample(self, data: bytes) -> None:
        try:
            stamp_ns = cdr.header_stamp(data)
        except cdr.CdrError as exc:
            self.log.warning(f'no display copy of a joint_states message: {exc}',
                             throttle_duration_sec=5.0)
            return
        self._sample_ns = stamp_ns
        if self.display is not None:
            self.display.offer(stamp_ns, data)

    def _diagnostic(self, index: int, data: bytes) -> None:
        try:
            value = convert.float_from_cdr(data)
        except ConversionError as exc:
            self.log.warning(f'a diagnostic left out of the display copy: {exc}',
                             throttle_duration_sec=5.0)
            return
        values = self._sets.add(index, value)
        if (values is not None and self._sample_ns is not None
                and self.diagnostics.due(self._sample_ns)):
            self.diagnostics.publish(cdr.pack_display_diagnostics(self._sample_ns, values))

    def _wait_until(self, t0: int, first: int, log_time: int) -> None:
        """Sleep until log_time is due (see the module doc), publishing /clock meanwhile."""
        due = t0 + int((log_time - first) / self.rate)
        while True:
            if self.stop.is_set():
                raise Stopped()
            now = time.monotonic_ns()
            if self.clock is not None and now >= self._next_clock:
                bag_ns = first + int((now - t0) * self.rate)
                self.clock.publish(Clock(clock=convert.ns_to_time(bag_ns)))
                self._next_clock += self.clock_period_ns
            if now >= due:
                return
            wake = min(due, self._next_clock) if self.clock is not None else due
            time.sleep(min(max(0.0, (wake - now) / 1e9), _MAX_SLEEP_S))   # a late tick: 0


class PlayerNode(Node):
    """The player as a node: plays an open bag in its own thread (see the module doc)."""

    def __init__(self, bag: BagReader, topics: list[str] | None, rate: float, start_s: float,
                 loop: bool, clock_hz: float | None, wait_s: float | None) -> None:
        super().__init__(names.PLAYER_NODE, namespace=names.NAMESPACE)
        self._stop = threading.Event()
        self.player = Player(self, bag, topics, rate, start_s, loop, clock_hz, self._stop)
        self.wait_s = wait_s
        self.done = Future()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        """Start playing (rip_core.runtime, once the node spins)."""
        self._thread = threading.Thread(target=self._play, name='player', daemon=True)
        self._thread.start()

    def _play(self) -> None:
        try:
            player = self.player
            if self.wait_s is not None and not player.wait_for_subscribers(self.wait_s):
                if not self._stop.is_set():
                    raise BagError(f'not every topic had a subscriber after {self.wait_s:g} s')
            else:
                player.run()
        except Exception as exc:   # the runtime raises it after the teardown
            self.done.set_exception(exc)
        else:
            self.done.set_result(player.published)

    def finish(self) -> None:
        """Stop playing between two messages and wait for the thread (rip_core.runtime)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()


def play(path: str, topics: list[str] | None = None, rate: float = 1.0, start_s: float = 0.0,
         loop: bool = False, clock_hz: float | None = None, wait_s: float | None = None,
         ros_args: list[str] | None = None) -> int:
    """
    Open the bag, play it through a PlayerNode; return the messages published.

    BagError if the bag cannot be read or lacks a topic, or no subscriber came in wait_s.
    """
    made: list[PlayerNode] = []

    def make_node() -> PlayerNode:
        made.append(PlayerNode(bag, topics, rate, start_s, loop, clock_hz, wait_s))
        return made[-1]

    with BagReader(path) as bag:
        spin_node(names.PLAYER_NODE, make_node, args=ros_args)
    return made[0].player.published if made else 0
