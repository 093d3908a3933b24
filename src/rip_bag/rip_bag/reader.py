# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
BagReader: the messages of a finished bag, for tools and analysis.

    with BagReader('bags/run1') as bag:
        bag.topics['/rip/joint_states'].message_count
        for topic, log_time_ns, msg in bag.messages(['/rip/joint_states']):   # ROS messages
            ...
        for topic, log_time_ns, value in bag.tuples([...], progress=print):     # core tuples
            ...

Messages come in log-time order (receive time, ns since the Unix epoch). The reader uses
the file's summary (index); a file without one raises TruncatedBagError (recoverable with
`rip bag recover`) and any unreadable record raises CorruptBagError - never a bare mcap,
struct or decompression error. Decoding imports the recorded type's Python module
(pkg.msg.Type) and deserializes the CDR bytes with rclpy; those imports happen on first
decode, so reading summaries and raw bytes needs no ROS.

Columns (BagReader.columns, rip_bag.columns) are what analysis works with: per topic numpy
arrays of log time, publish time and sequence, and the fields of the graph's fixed-layout
messages decoded with numpy (rip_msgs.cdr) - a chunk read once, no Python object per message.

Tuples (BagReader.tuples) are what the core works with, via rip_msgs.convert:
  sensor_msgs/msg/JointState             (stamp_ns, (q1, q2, dq1, dq2), applied arm torque)
  trajectory_msgs/msg/JointTrajectoryPoint  (q_d, q_d', q_d'')
  std_msgs/msg/Float64, std_msgs/msg/String  the data field
  any other type                          the ROS message itself
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Callable, Iterable, Iterator, NamedTuple

import zstandard
from mcap.exceptions import McapError
from mcap.data_stream import ReadDataStream
from mcap.reader import SeekingReader
from mcap.records import ChunkIndex, MessageIndex

from rip_bag import layout
from rip_bag.bag_metadata import ROSBAG2_RECORD, Topic
from rip_bag.columns import Columns, IndexMismatch, TopicRows, read_indexed, read_sequential
from rip_bag.errors import CorruptBagError, TruncatedBagError
from rip_bag.msgdef import message_class
from rip_bag.scan import MAGIC, check_magic
from rip_msgs.cdr import Layout

PROGRESS_EVERY = 1000   # messages between two progress callbacks
_READ_ERRORS = (McapError, ValueError, struct.error, RuntimeError, EOFError,
                zstandard.ZstdError)

Progress = Callable[[int, int], None]   # (messages done, messages in the selection)


class RawMessage(NamedTuple):
    topic: str
    type: str
    log_time: int       # ns, receive time at the recorder
    publish_time: int   # ns, source timestamp of the publisher
    data: bytes         # CDR
    sequence: int = 0   # the publisher's sequence number mod 2**32 (0 = not recorded)


def open_indexed(mcap: Path, handle) -> SeekingReader:
    """
    Return an mcap reader on an open file whose summary is intact.

    Else TruncatedBagError (no footer) or CorruptBagError (unreadable or missing summary).
    """
    size = check_magic(mcap)
    handle.seek(max(0, size - len(MAGIC)))
    if handle.read(len(MAGIC)) != MAGIC:
        raise TruncatedBagError(f'{mcap} is truncated (no footer): the recording was not '
                                f'closed; `rip bag recover {mcap.parent}` makes it readable')
    handle.seek(0)
    try:
        reader = SeekingReader(handle, validate_crcs=True)
        summary = reader.get_summary()
    except _READ_ERRORS as exc:
        raise CorruptBagError(f'{mcap}: unreadable summary ({type(exc).__name__}: {exc}); '
                              f'`rip bag recover {mcap.parent}` rebuilds it') from None
    if summary is None or summary.statistics is None:
        raise CorruptBagError(f'{mcap} has no summary statistics (not indexed); '
                              f'`rip bag recover {mcap.parent}` rebuilds them')
    return reader


class BagReader:
    """A finished bag opened for reading; a context manager closing the file."""

    def __init__(self, path: str | Path) -> None:
        self.paths = layout.resolve(path)
        self._file = open(self.paths.mcap, 'rb')
        try:
            self._reader = open_indexed(self.paths.mcap, self._file)
        except BaseException:
            self._file.close()
            raise
        summary = self._reader.get_summary()
        stats = summary.statistics
        self.start_ns = stats.message_start_time
        self.end_ns = stats.message_end_time
        self.message_count = stats.message_count
        self.file_size = self.paths.mcap.stat().st_size
        self.topics: dict[str, Topic] = {}
        self._envelopes: dict[str, Columns] = {}   # of the topics read as columns so far
        for channel in summary.channels.values():
            schema = summary.schemas.get(channel.schema_id)
            topic = Topic.from_channel(channel.topic, schema.name if schema else '',
                                       channel.metadata,
                                       stats.channel_message_counts.get(channel.id, 0))
            known = self.topics.setdefault(topic.name, topic)
            if known is not topic:
                known.message_count += topic.message_count

    def __enter__(self) -> 'BagReader':
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._file.close()

    def time_range(self, topic: str) -> tuple[int, int] | None:
        """
        (first, last) log time of `topic` in ns, None if it has no messages.

        From the message indexes of the chunks that can hold its first and last message (no
        chunk is decompressed).
        """
        summary = self._reader.get_summary()
        ids = {c.id for c in summary.channels.values() if c.topic == topic}
        chunks = [c for c in summary.chunk_indexes if ids & c.message_index_offsets.keys()]
        if not chunks:
            return None
        first, last = 2**64, 0
        for chunk in sorted(chunks, key=lambda c: c.message_start_time):
            if chunk.message_start_time > first:
                break
            first = min([first, *self._index_times(chunk, ids)])
        for chunk in sorted(chunks, key=lambda c: c.message_end_time, reverse=True):
            if chunk.message_end_time < last:
                break
            last = max([last, *self._index_times(chunk, ids)])
        return first, last

    def _index_times(self, chunk: ChunkIndex, ids: set[int]) -> list[int]:
        times = []
        try:
            for channel in ids & chunk.message_index_offsets.keys():
                self._file.seek(chunk.message_index_offsets[channel] + 9)   # opcode, length
                times += [t for t, _ in MessageIndex.read(ReadDataStream(self._file)).records]
        except _READ_ERRORS as exc:
            raise CorruptBagError(f'{self.paths.mcap}: unreadable message index ({exc})') from None
        return times

    def metadata(self) -> list[tuple[str, dict[str, str]]]:
        """Return the MCAP metadata records (name, map) in file order, e.g. 'rip_run'."""
        try:
            return [(m.name, dict(m.metadata)) for m in self._reader.iter_metadata()
                    if m.name != ROSBAG2_RECORD]
        except _READ_ERRORS as exc:
            raise CorruptBagError(
                f'{self.paths.mcap}: unreadable metadata record ({exc})') from None

    def raw(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
            progress: Progress | None = None) -> Iterator[RawMessage]:
        """Yield the serialized messages of `topics` (all if None) from `start_ns` on."""
        selected = set(self.topics) if topics is None else set(topics)
        total = sum(t.message_count for n, t in self.topics.items() if n in selected)
        done = 0
        try:
            for schema, channel, message in self._reader.iter_messages(
                    topics=sorted(selected), start_time=start_ns, log_time_order=True):
                yield RawMessage(channel.topic, schema.name if schema else '',
                                 message.log_time, message.publish_time, message.data,
                                 message.sequence)
                done += 1
                if progress is not None and done % PROGRESS_EVERY == 0:
                    progress(done, total)
        except _READ_ERRORS as exc:
            raise CorruptBagError(
                f'{self.paths.mcap}: unreadable record after {done} messages ({exc})') from None
        if progress is not None:
            progress(done, total)

    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                 progress: Progress | None = None) -> Iterator[tuple[str, int, object]]:
        """(topic, log_time_ns, ROS message) in log-time order."""
        for raw, msg in self.decoded(topics, start_ns, progress):
            yield raw.topic, raw.log_time, msg

    def decoded(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                progress: Progress | None = None) -> Iterator[tuple[RawMessage, object]]:
        """(RawMessage, its ROS message) in log-time order."""
        for raw in self.raw(topics, start_ns, progress):
            yield raw, self.deserialize(raw.type, raw.data, raw.topic, raw.log_time)

    def deserialize(self, type_name: str, data: bytes, topic: str, log_time: int) -> object:
        """
        Return the ROS message of one message's CDR bytes (rclpy).

        CorruptBagError if they do not decode.
        """
        from rclpy.serialization import deserialize_message
        cls = message_class(type_name)
        try:
            return deserialize_message(data, cls)
        except Exception as exc:   # rclpy raises whatever its C layer reports
            raise CorruptBagError(f'{self.paths.mcap}: a {type_name} message on {topic} '
                                  f'at {log_time} ns does not decode ({exc})') from None

    def columns(self, topics: Iterable[str] | None = None,
                layouts: dict[str, Layout | None] | None = None,
                progress: Progress | None = None) -> dict[str, Columns]:
        """
        {topic: Columns} of `topics` (all if None; a topic not in the bag has empty ones).

        The envelopes of every message, and for a topic in `layouts` its values by that layout
        and the CDR of the messages it does not decode (rip_bag.columns). Envelopes alone come
        from memory when an earlier call read the topics.
        """
        layouts = layouts or {}
        selected = list(self.topics) if topics is None else list(topics)
        if not layouts and all(t in self._envelopes for t in selected):
            return {t: self._envelopes[t] for t in selected}

        def empty_rows() -> dict[str, TopicRows]:
            return {t: TopicRows(t in layouts, layouts.get(t)) for t in selected}
        rows = empty_rows()
        total = sum(self.topics[t].message_count for t in selected if t in self.topics)
        done = 0

        def advance(messages: int) -> None:
            nonlocal done
            done += messages
            if progress is not None:
                progress(done, total)
        try:
            read_indexed(self._file, self._reader.get_summary(), rows, advance)
        except IndexMismatch:
            rows = empty_rows()
            read_sequential(self.raw([t for t in selected if t in self.topics],
                                     progress=progress), rows)
        except _READ_ERRORS as exc:
            raise CorruptBagError(f'{self.paths.mcap}: unreadable chunk ({exc})') from None
        result = {t: r.columns() for t, r in rows.items()}
        self._envelopes.update({t: Columns(c.log_time, c.publish_time, c.sequence)
                                for t, c in result.items()})
        return result

    def tuples(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
               progress: Progress | None = None) -> Iterator[tuple[str, int, object]]:
        """(topic, log_time_ns, value) with value as in the module doc's table."""
        converters = _tuple_converters()
        for topic, log_time, msg in self.messages(topics, start_ns, progress):
            convert = converters.get(self.topics[topic].type)
            yield topic, log_time, convert(msg) if convert else msg


def _tuple_converters() -> dict[str, Callable]:
    from rip_msgs import convert

    def data(msg):
        return msg.data
    return {'sensor_msgs/msg/JointState': convert.joint_state_to_tuple,
            'trajectory_msgs/msg/JointTrajectoryPoint': convert.reference_to_tuple,
            'std_msgs/msg/Float64': data,
            'std_msgs/msg/String': data}
