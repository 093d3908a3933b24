# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
BagWriter: one rosbag2-style bag (see rip_bag.layout) written through the `mcap` Writer.

    with BagWriter(layout.new_bag('bags/run1')) as bag:
        channel = bag.add_topic(Topic('/rip/torque_cmd', 'std_msgs/msg/Float64'), definition)
        bag.write(channel, cdr_bytes, log_time_ns, publish_time_ns)
        bag.flush()                              # e.g. every 0.5 s

File format: MCAP, profile 'ros2', library 'rip_bag'; one schema per message type (encoding
'ros2msg', name pkg/msg/Type, data = rip_bag.msgdef text), one channel per topic (message
encoding 'cdr', metadata per rip_bag.bag_metadata); messages in zstd-compressed chunks with
message indexes, and a summary (schemas, channels, statistics, chunk and metadata indexes)
at the end. Times are integer nanoseconds since the Unix epoch.

Durability: a chunk reaches the file when it exceeds CHUNK_SIZE bytes or at flush(), which
closes the chunk in progress and hands everything to the OS. A process killed between two
flushes loses only the open chunk; `rip bag recover` rebuilds the summary from the rest.
close() writes the summary and footer, then metadata.yaml. With replace=True the file is
written beside an existing one (NAME_0.mcap.partial) and renamed over it at close.
"""

from __future__ import annotations

import os

from mcap.writer import CompressionType, Writer

from rip_bag import bag_metadata
from rip_bag.bag_metadata import Topic
from rip_bag.errors import BagError, BagWriteError
from rip_bag.layout import BagPaths

CHUNK_SIZE = 1024 * 1024   # bytes of uncompressed records per chunk at most (plus one message)
LIBRARY = 'rip_bag'


class BagWriter:
    """
    Writes one bag directory; a context manager that finishes the file on exit.

    On an exception a recording is still finished (what was recorded is kept); a
    replacement (replace=True) is dropped instead, leaving the original untouched.
    """

    def __init__(self, paths: BagPaths, chunk_size: int = CHUNK_SIZE,
                 replace: bool = False) -> None:
        self.paths = paths
        self._target = (paths.mcap.with_name(paths.mcap.name + '.partial') if replace
                        else paths.mcap)
        try:
            paths.directory.mkdir(parents=True, exist_ok=True)
            self._file = open(self._target, 'wb' if replace else 'xb')
        except OSError as exc:
            raise BagError(f'cannot create {self._target}: {exc.strerror}') from None
        self._mcap = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        try:
            self._mcap.start(profile=bag_metadata.MCAP_PROFILE, library=LIBRARY)
        except OSError as exc:
            self.abandon()
            if replace:
                self._target.unlink(missing_ok=True)
            raise self._failed(exc) from None
        self._schemas: dict[str, int] = {}
        self._topics: dict[int, Topic] = {}
        self._counts: dict[int, int] = {}
        self.start_ns: int | None = None
        self.end_ns = 0
        self.closed = False

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None and self._target != self.paths.mcap:
            self.abort()
        elif exc_type is not None:
            try:
                self.close()
            except BagWriteError:
                pass       # the error on its way out is the one to report
        else:
            self.close()

    def _failed(self, exc: OSError) -> BagWriteError:
        return BagWriteError(f'cannot write {self._target}: {exc.strerror or exc} '
                             f'(errno {exc.errno})')

    @property
    def topics(self) -> list[Topic]:
        """Return the topics so far, with their message counts."""
        for channel, topic in self._topics.items():
            topic.message_count = self._counts[channel]
        return list(self._topics.values())

    def add_topic(self, topic: Topic, definition: str | None) -> int:
        """
        Register a channel (and its type's schema, once); returns the channel id.

        `definition` is the full message definition text (rip_bag.msgdef); None writes the
        channel without a schema (readers then cannot decode it).
        """
        schema_id = 0
        if definition is not None:
            schema_id = self._schemas.get(topic.type, 0)
            if not schema_id:
                schema_id = self._mcap.register_schema(
                    topic.type, bag_metadata.SCHEMA_ENCODING, definition.encode())
                self._schemas[topic.type] = schema_id
        channel = self._mcap.register_channel(topic.name, bag_metadata.MESSAGE_ENCODING,
                                              schema_id, topic.channel_metadata())
        self._topics[channel] = topic
        self._counts[channel] = 0
        return channel

    def write(self, channel: int, data: bytes, log_time: int, publish_time: int,
              sequence: int = 0) -> None:
        """One serialized (CDR) message; times in ns, sequence taken modulo 2**32."""
        try:
            self._mcap.add_message(channel, log_time, data, publish_time, sequence & 0xFFFFFFFF)
        except OSError as exc:
            raise self._failed(exc) from None
        self._counts[channel] += 1
        if self.start_ns is None or log_time < self.start_ns:
            self.start_ns = log_time
        if log_time > self.end_ns:
            self.end_ns = log_time

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        """Add an MCAP Metadata record (string to string map), e.g. name 'rip_run'."""
        try:
            self._mcap.add_metadata(name, {str(k): str(v) for k, v in data.items()})
        except OSError as exc:
            raise self._failed(exc) from None

    def flush(self) -> None:
        """Close the chunk in progress and hand all bytes written so far to the OS."""
        try:
            self._mcap.flush()
        except OSError as exc:
            raise self._failed(exc) from None

    def close(self) -> None:
        """Summary, footer and metadata.yaml; safe to call twice."""
        if self.closed:
            return
        self.closed = True
        info = bag_metadata.build(self.paths.mcap.name, self.topics, self.start_ns or 0,
                                  self.end_ns)
        try:
            self._mcap.add_metadata(bag_metadata.ROSBAG2_RECORD,
                                    {'serialized_metadata': bag_metadata.serialized(info)})
            self._mcap.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
        except OSError as exc:
            self.abandon()
            if self._target != self.paths.mcap:
                self._target.unlink(missing_ok=True)
            raise self._failed(exc) from None
        finally:
            self.abandon()
        try:
            if self._target != self.paths.mcap:
                os.replace(self._target, self.paths.mcap)
            bag_metadata.write(self.paths.metadata, info)
        except OSError as exc:
            raise self._failed(exc) from None

    def abandon(self) -> None:
        """
        Close the file as it is (after a write error).

        The chunks flushed before stay readable by `rip bag recover`; nothing more is written.
        """
        self.closed = True
        try:
            self._file.close()
        except OSError:
            pass          # the buffered tail could not be written either

    def abort(self) -> None:
        """Drop a replacement file unfinished (the file it would replace stays as it was)."""
        self.abandon()
        if self._target != self.paths.mcap:
            self._target.unlink(missing_ok=True)
