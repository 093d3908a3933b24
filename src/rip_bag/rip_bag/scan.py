# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Fault-tolerant sequential reading of an MCAP file, record by record.

For files whose summary cannot be used - typically a recording cut off by SIGKILL, which
ends inside or after the last chunk with no summary and no footer. `rip bag recover` and
`rip bag info` use it.

Rules: the file must start with the 8-byte MCAP magic. Each record is opcode (1 byte),
length (uint64 LE), body; a record must lie wholly inside the file, and a chunk must
decompress to its stated size and match its CRC. The scan stops at the first record that
breaks a rule - the torn tail - and `Scanner.problem` says what it was; everything before
it is yielded. Records after DataEnd (the summary section) are checked for length only.
"""

from __future__ import annotations

import struct
from io import BytesIO
from pathlib import Path
from typing import Iterator

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Header, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

from rip_bag.errors import BagNotFoundError, EmptyBagError, NotMcapError

MAGIC = b'\x89MCAP0\r\n'
_RECORD_HEAD = struct.Struct('<BQ')
_CONTENT = {Opcode.HEADER: Header, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
            Opcode.METADATA: Metadata}
_DECODE_ERRORS = (McapError, ValueError, struct.error, RuntimeError, zstandard.ZstdError)


def check_magic(path: Path) -> int:
    """Return the file size of an MCAP file; BagNotFoundError, EmptyBagError or NotMcapError."""
    try:
        with open(path, 'rb') as handle:
            head = handle.read(len(MAGIC))
            size = handle.seek(0, 2)
    except FileNotFoundError:
        raise BagNotFoundError(f'no such bag: {path}') from None
    except OSError as exc:
        raise BagNotFoundError(f'cannot read {path}: {exc.strerror}') from None
    if size == 0:
        raise EmptyBagError(f'{path} is empty (0 bytes), not an MCAP file')
    if head != MAGIC:
        raise NotMcapError(f'{path} is not an MCAP file (it starts with {head[:8]!r})')
    return size


class Scanner:
    """
    Reads an MCAP file front to back; after records() ends, the fields say how it ended.

    complete     True if the footer and the closing magic were reached
    valid_bytes  offset just past the last good record
    file_size    bytes in the file
    chunks       chunks read intact
    problem      '' or what stopped the scan (e.g. 'torn Chunk record at byte 123')
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.file_size = check_magic(self.path)
        self.valid_bytes = len(MAGIC)
        self.complete = False
        self.chunks = 0
        self.problem = ''

    def records(self) -> Iterator[McapRecord]:
        """Header, Schema, Channel, Message and Metadata records, in file order."""
        with open(self.path, 'rb') as handle:
            handle.seek(self.valid_bytes)
            in_summary = False
            while True:
                offset = self.valid_bytes
                head = handle.read(_RECORD_HEAD.size)
                if len(head) < _RECORD_HEAD.size:
                    self.problem = (f'file ends at byte {self.file_size} without a footer'
                                    if not head else f'torn record header at byte {offset}')
                    return
                opcode, length = _RECORD_HEAD.unpack(head)
                name = _opcode_name(opcode)
                if offset + _RECORD_HEAD.size + length > self.file_size:
                    present = self.file_size - offset - _RECORD_HEAD.size
                    self.problem = (f'torn {name} record at byte {offset} ({length} bytes '
                                    f'declared, {present} present)')
                    return
                body = handle.read(length)
                if opcode == Opcode.FOOTER:
                    self.valid_bytes = offset + _RECORD_HEAD.size + length
                    self.complete = handle.read(len(MAGIC)) == MAGIC
                    if self.complete:
                        self.valid_bytes += len(MAGIC)
                    else:
                        self.problem = f'no closing magic after the footer at byte {offset}'
                    return
                try:
                    records = [] if in_summary else _decode(opcode, body)
                except _DECODE_ERRORS as exc:
                    self.problem = f'unreadable {name} record at byte {offset}: {exc}'
                    return
                if opcode == Opcode.CHUNK:
                    self.chunks += 1
                in_summary = in_summary or opcode == Opcode.DATA_END
                self.valid_bytes = offset + _RECORD_HEAD.size + length
                yield from records


def _decode(opcode: int, body: bytes) -> list[McapRecord]:
    stream = ReadDataStream(BytesIO(body))
    if opcode == Opcode.CHUNK:
        return breakup_chunk(Chunk.read(stream), validate_crc=True)
    if opcode == Opcode.MESSAGE:
        return [Message.read(stream, len(body))]
    if opcode in _CONTENT:
        return [_CONTENT[opcode].read(stream)]
    return []   # indexes, statistics, summary offsets, DataEnd, attachments: not needed


def _opcode_name(opcode: int) -> str:
    try:
        return Opcode(opcode).name.title().replace('_', '')
    except ValueError:
        return f'unknown (opcode {opcode:#04x})'
