# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The messages of a bag's topics as numpy columns, read chunk by chunk (BagReader.columns).

Per topic: the envelopes of its messages - log time, publish time, sequence - in log-time
order (ties in file order, as BagReader.raw gives them), and for a topic asked to be decoded
the values of its rip_msgs.cdr layout (one array per field, 0 in rows the layout did not decode)
plus the CDR bytes of every message the layout did not decode, for the general decoder.

How: the summary's chunk indexes locate every chunk and its message indexes (per channel,
the log time and offset of each message in the decompressed chunk). A chunk is read once,
decompressed and CRC-checked as the mcap reader does, and the envelopes and payloads of its
messages are gathered with numpy at the indexed offsets: no Python object per message. The
indexes are checked against the chunk before they are trusted: each indexed offset must hold
a message record of that channel and log time, lying inside the chunk; the records must
follow one another with only non-message records between them; and the entries per channel
must add up to the summary's message count. A bag without message indexes, whose indexes do
not agree with its chunks, with messages outside chunks or with chunks compressed otherwise
than zstd or not at all is read with the sequential reader instead (BagReader.raw): the same
columns, slower.
"""

from __future__ import annotations

import io
import struct
import zlib
from dataclasses import dataclass, field
from typing import Callable, Iterable

import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Chunk, ChunkIndex

from rip_msgs.cdr import ByteBuffer, Layout

_RECORD_HEAD = struct.Struct('<BQ')          # opcode, record length
_INDEX_HEAD = struct.Struct('<BQHI')         # MessageIndex: + channel id, entries' bytes
# a Message record: opcode u8, length u64, channel u16, sequence u32, log and publish time
# u64, data: offsets of the fields
_LENGTH_AT, _CHANNEL_AT, _SEQUENCE_AT, _LOG_TIME_AT, _PUBLISH_AT, _DATA_AT = 1, 9, 11, 15, 23, 31
_DATA_AFTER = _DATA_AT - _RECORD_HEAD.size   # record length - data length


class IndexMismatch(Exception):
    """The message indexes cannot be used for this file (the module doc's rules)."""


@dataclass
class Columns:
    """One topic's messages in log-time order."""

    log_time: np.ndarray                  # int64 ns
    publish_time: np.ndarray              # int64 ns
    sequence: np.ndarray                  # int64, 0 = not recorded
    values: dict[str, np.ndarray] = field(default_factory=dict)   # layout field: per row
    rest: dict[int, tuple[str, bytes]] = field(default_factory=dict)   # row: (type, CDR)


class TopicRows:
    """
    A topic's rows gathered piece by piece (chunks, or the sequential reader).

    Decoded when `decode`: by `layout` for messages of its type, kept as bytes otherwise.
    """

    def __init__(self, decode: bool, layout: Layout | None) -> None:
        self.decode, self.layout = decode, layout
        self._pieces: list[tuple[np.ndarray, ...]] = []
        self._values: list[dict[str, np.ndarray]] = []
        self._rest: list[tuple[int, str, bytes]] = []
        self._count = 0

    def add(self, type_name: str, envelope: tuple[np.ndarray, ...], buffer: ByteBuffer,
            offsets: np.ndarray, lengths: np.ndarray) -> None:
        """
        Messages of one type.

        `envelope` = (log time, publish time, sequence, position in the file), data at
        buffer.data[offsets:offsets + lengths].
        """
        self._pieces.append(envelope)
        if self.decode:
            ok = np.zeros(len(offsets), dtype=bool)
            values = {}
            if self.layout is not None:
                if type_name == self.layout.type_name:
                    ok, values = self.layout.decode(buffer, offsets, lengths)
                else:
                    values = self.layout.zeros(len(offsets))
            self._values.append(values)
            self._rest += [(self._count + i, type_name,
                            bytes(buffer.data[offsets[i]:offsets[i] + lengths[i]]))
                           for i in np.flatnonzero(~ok)]
        self._count += len(offsets)

    def columns(self) -> Columns:
        """Return the rows in log-time order, ties in file order."""
        if not self._pieces:
            empty = np.zeros(0, dtype=np.int64)
            values = self.layout.zeros(0) if self.decode and self.layout else {}
            return Columns(empty, empty, empty, values)
        log, publish, sequence, position = (np.concatenate(c).astype(np.int64)
                                            for c in zip(*self._pieces))
        values = {name: np.concatenate([v[name] for v in self._values])
                  for name in (self._values[0] if self._values else ())}
        rest = {i: (t, data) for i, t, data in self._rest}
        if (np.diff(log) < 0).any() or (np.diff(position) <= 0).any():
            order = np.lexsort((position, log))
            row = np.empty_like(order)
            row[order] = np.arange(len(order))
            log, publish, sequence = log[order], publish[order], sequence[order]
            values = {name: column[order] for name, column in values.items()}
            rest = {int(row[i]): value for i, value in rest.items()}
        return Columns(log, publish, sequence, values, rest)


def read_indexed(handle, summary, rows: dict[str, TopicRows],
                 progress: Callable[[int], None]) -> None:
    """
    Fill `rows` (topic: TopicRows) from the chunks through their message indexes.

    IndexMismatch when the module doc's rules rule them out. `progress(messages)` after each
    chunk.
    """
    wanted = {cid: c.topic for cid, c in summary.channels.items() if c.topic in rows}
    types = {cid: summary.schemas[c.schema_id].name if c.schema_id in summary.schemas else ''
             for cid, c in summary.channels.items()}
    expected = summary.statistics.channel_message_counts
    if any(expected.get(cid, 0) for cid in wanted) and not all(
            c.message_index_offsets for c in summary.chunk_indexes):
        raise IndexMismatch('a chunk without message indexes')
    found = dict.fromkeys(wanted, 0)
    base = 0   # position of the chunk's first byte among all chunks' records, in file order
    for chunk_index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
        mine = wanted.keys() & chunk_index.message_index_offsets.keys()
        if not mine:
            continue
        buffer, entries = _read_chunk(handle, chunk_index)
        head = _indexed_messages(buffer, entries)
        done = 0
        for cid in sorted(mine):
            rows_of = head['channel'] == cid
            at, length = head['offset'][rows_of], head['length'][rows_of]
            found[cid] += len(at)
            done += len(at)
            envelope = (head['log_time'][rows_of], buffer.read('<u8', at + _PUBLISH_AT),
                        buffer.read('<u4', at + _SEQUENCE_AT), base + at)
            rows[wanted[cid]].add(types[cid], envelope, buffer, at + _DATA_AT,
                                  length - _DATA_AFTER)
        base += len(buffer.data)
        progress(done)
    if any(found[cid] != expected.get(cid, 0) for cid in wanted):
        raise IndexMismatch('message indexes and statistics disagree')


def read_sequential(messages: Iterable, rows: dict[str, TopicRows]) -> None:
    """Fill `rows` from BagReader.raw's RawMessages (any MCAP file it reads)."""
    gathered: dict[tuple[str, str], list] = {}
    for k, m in enumerate(messages):
        gathered.setdefault((m.topic, m.type), []).append((k, m))
    for (topic, type_name), numbered in gathered.items():
        order, msgs = zip(*numbered)
        envelope = tuple(np.array([getattr(m, name) for m in msgs], dtype=np.int64)
                         for name in ('log_time', 'publish_time', 'sequence'))
        lengths = np.array([len(m.data) for m in msgs], dtype=np.int64)
        rows[topic].add(type_name, (*envelope, np.array(order)),
                        ByteBuffer(b''.join(m.data for m in msgs)),
                        np.cumsum(lengths) - lengths, lengths)


def _read_chunk(handle, chunk_index: ChunkIndex) -> tuple[ByteBuffer, list[tuple]]:
    """(decompressed records, [(channel id, entries (n, 2): log time, offset)])."""
    start = chunk_index.chunk_start_offset
    handle.seek(start)
    block = handle.read(chunk_index.chunk_length + chunk_index.message_index_length)
    opcode, length = _RECORD_HEAD.unpack_from(block, 0)
    if opcode != Opcode.CHUNK or _RECORD_HEAD.size + length != chunk_index.chunk_length:
        raise IndexMismatch(f'no chunk record at byte {start}')
    chunk = Chunk.read(ReadDataStream(io.BytesIO(block[_RECORD_HEAD.size:_RECORD_HEAD.size
                                                       + length])))
    if chunk.compression == 'zstd':
        data = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == '':
        data = chunk.data
    else:
        raise IndexMismatch(f'chunk compression {chunk.compression!r}')
    if len(data) != chunk.uncompressed_size:
        raise ValueError(f'chunk at byte {start} decompresses to {len(data)} bytes, '
                         f'not {chunk.uncompressed_size}')
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise ValueError(f'crc validation failed in the chunk at byte {start}')
    entries = []
    for cid, offset in chunk_index.message_index_offsets.items():
        at = offset - start
        if not chunk_index.chunk_length <= at <= len(block) - _INDEX_HEAD.size:
            raise IndexMismatch(f'message index of channel {cid} outside its block')
        opcode, length, channel, size = _INDEX_HEAD.unpack_from(block, at)
        if (opcode != Opcode.MESSAGE_INDEX or channel != cid or size % 16
                or size + 6 > length or at + _RECORD_HEAD.size + length > len(block)):
            raise IndexMismatch(f'unreadable message index of channel {cid}')
        entries.append((cid, np.frombuffer(block, '<u8', size // 8,
                                           at + _INDEX_HEAD.size).reshape(-1, 2)))
    return ByteBuffer(data), entries


def _indexed_messages(buffer: ByteBuffer, entries: list[tuple]) -> dict[str, np.ndarray]:
    """
    Return {offset, channel, log_time, length} (int64) of every indexed message.

    In chunk order, after checking the entries against the records (module doc).
    """
    channel = np.concatenate([np.full(len(e), cid) for cid, e in entries])
    table = np.concatenate([e for _, e in entries])
    order = np.argsort(table[:, 1], kind='stable')
    channel, log_time, offsets = channel[order], table[order, 0], table[order, 1]
    size = len(buffer.data)
    if len(offsets) and int(offsets[-1]) + _DATA_AT > size:
        raise IndexMismatch('an indexed offset past the end of its chunk')
    offsets = offsets.astype(np.int64)
    length = buffer.read('<u8', offsets + _LENGTH_AT)
    if ((buffer.read('u1', offsets) != Opcode.MESSAGE).any()
            or (buffer.read('<u2', offsets + _CHANNEL_AT) != channel).any()
            or (buffer.read('<u8', offsets + _LOG_TIME_AT) != log_time).any()
            or (length < _DATA_AFTER).any() or (length > size).any()):
        raise IndexMismatch('an index entry that is not its message record')
    length = length.astype(np.int64)
    ends = offsets + _RECORD_HEAD.size + length
    starts = np.append(offsets, size)
    stops = np.insert(ends, 0, 0)
    if (stops > starts).any():
        raise IndexMismatch('overlapping records')
    for gap in np.flatnonzero(stops < starts):
        _only_other_records(buffer.data, int(stops[gap]), int(starts[gap]))
    return {'offset': offsets, 'channel': channel, 'log_time': log_time.astype(np.int64),
            'length': length}


def _only_other_records(data: bytes, start: int, stop: int) -> None:
    """Raise IndexMismatch unless data[start:stop] is whole records, none of them a Message."""
    at = start
    while at < stop:
        if at + _RECORD_HEAD.size > stop:
            raise IndexMismatch('a torn record between indexed messages')
        opcode, length = _RECORD_HEAD.unpack_from(data, at)
        if opcode == Opcode.MESSAGE:
            raise IndexMismatch('a message missing from the index')
        at += _RECORD_HEAD.size + length
    if at != stop:
        raise IndexMismatch('a record across an indexed message')
