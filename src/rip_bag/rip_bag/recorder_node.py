"""
The recorder node (names.RECORDER_NODE in names.NAMESPACE): the graph's topics into a bag.

    recorder [-o DIR] [--topics T [T ...]] [--duration S] [--late-ms MS] [--ros-args ...]
    rip bag record ...            (the same options, from the rip command)

Topics: every topic under /rip plus /rosout and /parameter_events (or exactly --topics,
relative names taken in /rip), hidden topics excluded. The graph is re-read every
SCAN_PERIOD_S, so topics that appear later are recorded too; a topic is subscribed once it
has a publisher, with the QoS matching all of its publishers (rip_bag.qos.record_qos:
reliable and transient_local only where every publisher is). A topic with several types is
skipped.

Per message (rip_bag.capture, raw bytes, no decoding): log_time = DDS receive timestamp,
publish_time = publisher's source timestamp, both ns since the Unix epoch; MCAP sequence =
publication sequence number mod 2**32.

Lock-step start (--subscribe-last T --require R ...): T is left unsubscribed until every
topic of R is subscribed and its subscription has matched at least one publisher (the
matched count, not the graph, which shows an endpoint before it has matched), and the
parameters of every node seen so far are fetched (a node busy starting, e.g. compiling its
kernels, answers late; the rerun needs the controller's values). The plant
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

Losses and lateness, per topic, logged as they happen and stored at close:
  lost  gaps in the publication sequence numbers while the topic has exactly one publisher
        (a reliable KEEP_LAST writer drops samples a stalled reader has not acknowledged;
        no message-lost event reaches rclpy for that). Topics with several publishers
        (/rosout) are not checked.
  late  messages received more than --late-ms after they were published (latched topics
        excepted: the sample a late joiner gets is old by design); max latency too.
Bag records (MCAP metadata): 'rip_run' and 'rip_params' (rip_bag.runinfo) and, at close,
'rip_recording': stop_time_ns, flush_period_s, late_threshold_ns, lost_total, late_total,
max_flush_ms (longest pause of the loop for a flush), nodes_seen, setup (sim if the plant
node was seen, rig if the driver, else unknown) and topics (JSON {topic: {received, lost,
late, max_latency_ns}}).

Stop: SIGINT, SIGTERM or --duration; the file is finished (summary, metadata.yaml) in
`finally`. A write error (disk full, file size limit, I/O error) stops the recording at
once with one line naming the file and the reason (exit code 2, so a launch stops its
set); the chunks flushed before it stay on disk for `rip bag recover`. The node's own
services (parameters, ...) are served by an executor in a background thread.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from dataclasses import dataclass

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
from rclpy.utilities import remove_ros_args

from rip_bag import layout, msgdef, qos
from rip_bag.bag_metadata import Topic
from rip_bag.capture import Capture
from rip_bag.completeness import RECORDING_RECORD
from rip_bag.errors import BagError, BagWriteError, SchemaNotFoundError, UnknownTypeError
from rip_bag.layout import BagPaths
from rip_bag.options import DEFAULT_LATE_MS, add_record_arguments
from rip_bag.param_fetch import ParameterFetcher
from rip_bag.runinfo import PARAMS_RECORD, RUN_RECORD, params_record, run_record
from rip_bag.writer import BagWriter
from rip_msgs import names, transport

FLUSH_PERIOD_S = 0.5       # chunk closed and flushed, parameters stored, losses reported
SCAN_PERIOD_S = 0.1        # graph re-read for new topics and nodes
MAX_HOLD_S = 90.0          # lock-step start: longest wait for the required topics [s]
_NO_HASH = 'INVALID'       # str(TypeHash()) when the middleware reports none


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

    def run(self, duration_s: float | None = None) -> None:
        """Record until the context shuts down (SIGINT/SIGTERM) or duration_s has passed."""
        now = time.monotonic_ns()
        stop_at = now + int(duration_s * 1e9) if duration_s else None
        next_scan = next_flush = now
        while self.node.context.ok():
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
            if namespace == names.NAMESPACE and full != own and full not in self.nodes_seen:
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

        Runs after the context may have shut down, so it does not log (rosout is gone).
        """
        for node, values, error in self.params.close():
            self.bag.add_metadata(PARAMS_RECORD, params_record(node, values, error))
        self.bag.add_metadata(RECORDING_RECORD, self.recording_record())
        self.capture.close()


class _ServiceThread:
    """Spins the node (services, parameter clients; not the capture) in a daemon thread."""

    def __init__(self, node) -> None:
        self._executor = SingleThreadedExecutor(context=node.context)
        self._executor.add_node(node)
        self._running = True
        self._thread = threading.Thread(target=self._spin, name='recorder-services', daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while self._running and self._executor.context.ok():
                self._executor.spin_once(timeout_sec=0.1)
        except ExternalShutdownException:
            pass

    def stop(self) -> None:
        self._running = False
        self._thread.join(2.0)
        self._executor.shutdown()


@dataclass
class RecordingResult:
    """Where a finished recording is and its per-topic counters (TopicRecord.stats())."""

    paths: BagPaths
    topics: dict[str, dict]

    def format(self) -> str:
        width = max((len(n) for n in self.topics), default=5)
        lines = [f'bag: {self.paths.directory}',
                 f'  {"topic":<{width}}  {"messages":>8}  {"lost":>5}  {"late":>5}  max latency']
        for name, st in sorted(self.topics.items()):
            lines.append(f'  {name:<{width}}  {st["received"]:>8}  {st["lost"]:>5}  '
                         f'{st["late"]:>5}  {st["max_latency_ns"] / 1e6:.1f} ms')
        return '\n'.join(lines)


def record(output: str | None = None, topics: list[str] | None = None,
           duration_s: float | None = None, late_ms: float = DEFAULT_LATE_MS,
           ros_args: list[str] | None = None, subscribe_last: str | None = None,
           require: list[str] | None = None) -> RecordingResult:
    """
    Record until SIGINT/SIGTERM or duration_s (module doc).

    BagError if the output cannot be created.
    """
    paths = layout.new_bag(output)
    transport.init(args=ros_args)
    node = services = None
    try:
        node = rclpy.create_node(names.RECORDER_NODE, namespace=names.NAMESPACE)
        services = _ServiceThread(node)
        failed = None
        with BagWriter(paths) as bag:
            node.get_logger().info(f'recording to {paths.directory}')
            recorder = Recorder(node, bag, topics, late_ms, subscribe_last, require)
            try:
                recorder.run(duration_s)
            except (KeyboardInterrupt, ExternalShutdownException):
                pass
            except _rclpy.RCLError:   # SIGINT/SIGTERM shut the context during a graph query
                if node.context.ok():
                    raise
            except BagWriteError as exc:
                failed = exc
            finally:
                if failed is None:
                    recorder.close()
                else:                 # nothing more to write: keep what was flushed
                    recorder.capture.close()
                    bag.abandon()
        if failed is not None:
            raise BagWriteError(f'recording stopped: {failed}; the bag up to the last flush '
                                f'(every {FLUSH_PERIOD_S:g} s) is kept: `rip bag recover '
                                f'{paths.directory}` makes it complete') from None
        stats = {n: r.stats() for n, r in recorder.records.items()}
    finally:
        if services is not None:
            services.stop()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return RecordingResult(paths, stats)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv if argv is None else argv
    parser = argparse.ArgumentParser(prog='recorder', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_record_arguments(parser)
    args = parser.parse_args(remove_ros_args(argv)[1:])
    try:
        result = record(args.output, args.topics, args.duration, args.late_ms, ros_args=argv,
                        subscribe_last=args.subscribe_last, require=args.require)
    except BagError as exc:
        print(f'recorder: error: {exc}', file=sys.stderr)
        return 2
    print(result.format())
    return 0


if __name__ == '__main__':
    sys.exit(main())
