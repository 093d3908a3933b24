# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Recorder: the graph's topics into a bag, driven by RecorderNode's capture thread.

Topics: every topic under /rip plus /rosout and /parameter_events (or exactly --topics,
relative names taken in /rip), hidden topics excluded. The graph is re-read every
SCAN_PERIOD_S, so topics that appear later are recorded too; a topic is subscribed once it
has a publisher, with the QoS matching all of its publishers (rip_bag.qos.record_qos:
reliable and transient_local only where every publisher is). A topic with several types is
skipped.

Per message (rip_bag.capture, raw bytes, no decoding): the times, sequence number and
counters of rip_bag.topic_stats.

Lock-step start (--subscribe-last T --require R ...): T is left unsubscribed until every
topic of R is subscribed and its subscription has matched at least one publisher (the
matched count, not the graph, which shows an endpoint before it has matched), and the
parameters of every node seen so far (hidden ones aside) are fetched (a node busy
starting, e.g. compiling its kernels, answers late; the rerun needs the controller's
values). The plant
publishes sample 0 only when joint_states has as many matched readers as the launch
started, so with T = joint_states the recorder holds every loop topic from t = 0.

A required topic that has no publisher after MAX_HOLD_S is reported and the recording
starts without it rather than holding the run for ever.

Lock-step pacing (with --subscribe-last): after each poll the recorder publishes on
recorder/progress (std_msgs/Int64) the publication sequence number of the latest message of
that topic it has taken. The lock-step plant runs as fast as the loop allows and holds its
next sample while it is more than rip_sim.plant_node.PACE_WINDOW samples ahead of that, so a
recorder slowed down by a busy machine slows the run instead of losing messages (DDS
repairs a lost sample only from the writer's queue, and a stalled reader can fall behind it).

Durability: every FLUSH_PERIOD_S the chunk in progress is closed and flushed to the OS, so a
SIGKILL loses at most about FLUSH_PERIOD_S of data (`rip bag recover` repairs the file).

Losses and lateness (rip_bag.topic_stats), per topic, are logged as they happen and
stored at close.

Bag records (MCAP metadata): 'rip_run' and 'rip_params' (rip_bag.runinfo) and, at close,
'rip_recording': stop_time_ns, flush_period_s, late_threshold_ns, lost_total, late_total,
max_flush_ms (longest pause of the loop for a flush), nodes_seen, setup (sim if the plant
node was seen, rig if the driver, else unknown) and topics (JSON {topic: {received, lost,
late, max_latency_ns}}).
"""

from __future__ import annotations

import json
import threading
import time

from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden

from rip_bag import msgdef, qos
from rip_bag.bag_metadata import Topic
from rip_bag.capture import Capture
from rip_bag.completeness import RECORDING_RECORD
from rip_bag.errors import SchemaNotFoundError, UnknownTypeError
from rip_bag.options import DEFAULT_LATE_MS
from rip_bag.param_fetch import ParameterFetcher
from rip_bag.runinfo import PARAMS_RECORD, RUN_RECORD, params_record, run_record
from rip_bag.topic_stats import TopicRecord
from rip_bag.writer import BagWriter
from rip_msgs import names

FLUSH_PERIOD_S = 0.5       # chunk closed and flushed, parameters stored, losses reported
SCAN_PERIOD_S = 0.1        # graph re-read for new topics and nodes
MAX_HOLD_S = 90.0          # lock-step start: longest wait for the required topics [s]
_NO_HASH = 'INVALID'       # str(TypeHash()) when the middleware reports none


class Recorder:
    """Subscribes to the wanted topics of the graph and writes them to `bag`; see module doc."""

    def __init__(self, node, bag: BagWriter, topics: list[str] | None,
                 late_ms: float = DEFAULT_LATE_MS, subscribe_last: str | None = None,
                 require: list[str] | None = None) -> None:
        self.node = node
        self.bag = bag
        self.explicit = {names.qualified(t) for t in topics} if topics else None
        self.late_ns = int(late_ms * 1e6)
        self.log = node.get_logger()
        self.capture = Capture(node)
        self.params = ParameterFetcher(node)
        self.records: dict[str, TopicRecord] = {}
        self.skipped: set[str] = set()
        self.nodes_seen: set[str] = set()
        self.max_flush_ns = 0
        self.last = names.qualified(subscribe_last) if subscribe_last else None
        self.pace_topic = self.last
        self.required = {names.qualified(t) for t in require or ()}
        self._hold_since = time.monotonic()
        self.handles: dict[str, object] = {}
        self.progress = None          # lock-step pacing: publisher of RECORDER_PROGRESS
        self._progress_sent = 0
        if self.last is not None:
            from std_msgs.msg import Int64
            from rip_msgs.qos import CONTROL_PUB_QOS
            self.progress = node.create_publisher(Int64, names.RECORDER_PROGRESS,
                                                  CONTROL_PUB_QOS)
            self._progress_msg = Int64()
        bag.add_metadata(RUN_RECORD, run_record(time.time_ns()))

    def wanted(self, topic: str) -> bool:
        if self.explicit is not None:
            return topic in self.explicit
        if topic_or_service_is_hidden(topic) or topic == names.qualified(names.RECORDER_PROGRESS):
            return False
        return (topic.startswith(names.NAMESPACE + '/')
                or topic in (names.ROSOUT, names.PARAMETER_EVENTS))

    def run(self, stop: threading.Event, duration_s: float | None = None) -> None:
        """Record until `stop` is set (then call capture.wake()) or duration_s has passed."""
        now = time.monotonic_ns()
        stop_at = now + int(duration_s * 1e9) if duration_s else None
        next_scan = next_flush = now
        while not stop.is_set():
            now = time.monotonic_ns()
            if now >= next_flush:
                self.flush()
                next_flush = now + int(FLUSH_PERIOD_S * 1e9)
            if now >= next_scan:
                self.rescan()
                next_scan = now + int(SCAN_PERIOD_S * 1e9)
            if stop_at is not None and now >= stop_at:
                return
            wake = min(next_flush, next_scan, stop_at or next_scan)
            self.capture.poll(wake - time.monotonic_ns())
            if self.progress is not None:
                self.report_progress()

    def report_progress(self) -> None:
        """
        Lock-step pacing.

        Tell the plant how far joint_states has been taken (its publication sequence number),
        once per poll when it moved on.
        """
        record = self.records.get(self.pace_topic)
        if record is not None and record.last_seq != self._progress_sent:
            self._progress_sent = self._progress_msg.data = record.last_seq
            self.progress.publish(self._progress_msg)

    def flush(self) -> None:
        """Flush the bag, store fetched parameters, report new losses."""
        started = time.monotonic_ns()
        self.bag.flush()
        self.max_flush_ns = max(self.max_flush_ns, time.monotonic_ns() - started)
        self._store_params(self.params.poll())
        self.report()

    def held(self, topic: str) -> bool:
        """Tell whether `topic` is the --subscribe-last one and a required one is unmatched."""
        if topic != self.last:
            return False
        missing = sorted(t for t in self.required
                         if t not in self.handles or self.handles[t].get_publisher_count() == 0)
        if not self.params.busy and not missing:
            self.log.info(f'{len(self.required)} required topics matched; subscribing {topic}')
            self.last = None
            return False
        if time.monotonic() - self._hold_since > MAX_HOLD_S:
            self.log.error(f'no publisher of {", ".join(missing) or "the node parameters"} '
                           f'after {MAX_HOLD_S:g} s; subscribing {topic} anyway (the bag '
                           'will say what it missed)')
            self.last = None
            return False
        return True

    def rescan(self) -> None:
        for topic, types in self.node.get_topic_names_and_types():
            if (topic in self.records or topic in self.skipped or not self.wanted(topic)
                    or self.held(topic)):
                continue
            if len(types) != 1:
                self.log.warning(f'not recording {topic}: it has several types {types}')
                self.skipped.add(topic)
                continue
            publishers = self.node.get_publishers_info_by_topic(topic)
            if publishers:
                self._subscribe(topic, types[0], publishers)
        own = f'{self.node.get_namespace()}/{self.node.get_name()}'
        for name, namespace in self.node.get_node_names_and_namespaces():
            full = f'{namespace.rstrip("/")}/{name}'
            # a hidden node ('_' name, e.g. the live view's sampler) has no parameters to keep
            if (namespace == names.NAMESPACE and full != own and not name.startswith('_')
                    and full not in self.nodes_seen):
                self.nodes_seen.add(full)
                self.params.request(full)

    def _subscribe(self, topic: str, type_name: str, publishers) -> None:
        try:
            msg_class = msgdef.message_class(type_name)
        except UnknownTypeError as exc:
            self.log.warning(f'not recording {topic}: {exc}')
            self.skipped.add(topic)
            return
        try:
            definition = msgdef.message_definition(type_name)
        except SchemaNotFoundError as exc:
            self.log.warning(f'recording {topic} without a schema (readers cannot decode '
                             f'it): {exc}')
            definition = None
        offered = [qos.profile_to_dict(p.qos_profile) for p in publishers]
        type_hash = str(publishers[0].topic_type_hash)
        topic_info = Topic(topic, type_name, offered, '' if type_hash == _NO_HASH else type_hash)
        channel = self.bag.add_topic(topic_info, definition)
        record = TopicRecord(topic, channel, self.bag.write, qos.is_latched(offered),
                             self.late_ns, self.node.count_publishers)
        self.records[topic] = record
        self.handles[topic] = self.capture.add(topic, msg_class, qos.record_qos(offered),
                                               record.on_message)
        self.log.info(f'recording {topic} [{type_name}] {qos.summary(offered)}')

    def _store_params(self, results) -> None:
        for node, values, error in results:
            self.bag.add_metadata(PARAMS_RECORD, params_record(node, values, error))
            if values is None:
                self.log.warning(f'no parameters of {node}: {error}')

    def report(self) -> None:
        """Log new losses and late messages since the last report."""
        for rec in self.records.values():
            lost, late = rec.reported
            if rec.lost > lost:
                self.log.warning(f'lost {rec.lost - lost} messages on {rec.name} '
                                 f'(sequence gaps; {rec.lost} in total)')
            if rec.late > late:
                self.log.warning(f'{rec.late - late} late messages on {rec.name} (received > '
                                 f'{self.late_ns / 1e6:g} ms after publishing; max '
                                 f'{rec.max_latency_ns / 1e6:.1f} ms)')
            rec.reported = (rec.lost, rec.late)

    def recording_record(self) -> dict[str, str]:
        """Return the 'rip_recording' record (module doc)."""
        nodes = sorted(self.nodes_seen)
        short = {n.rsplit('/', 1)[-1] for n in nodes}
        setup = ('sim' if names.PLANT_NODE in short else
                 'rig' if names.DRIVER_NODE in short else 'unknown')
        return {
            'stop_time_ns': str(time.time_ns()),
            'flush_period_s': str(FLUSH_PERIOD_S),
            'late_threshold_ns': str(self.late_ns),
            'lost_total': str(sum(r.lost for r in self.records.values())),
            'late_total': str(sum(r.late for r in self.records.values())),
            'max_flush_ms': f'{self.max_flush_ns / 1e6:.3f}',
            'nodes_seen': ','.join(nodes),
            'setup': setup,
            'topics': json.dumps({n: r.stats() for n, r in sorted(self.records.items())}),
        }

    def close(self) -> None:
        """
        Store pending parameters and the recording's statistics; release the subscriptions.

        Call it after run() has returned.
        """
        self._store_params(self.params.close())
        self.bag.add_metadata(RECORDING_RECORD, self.recording_record())
        self.capture.close()
