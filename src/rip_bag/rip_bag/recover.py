# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip bag recover`: make a cut-off recording a complete bag again, in place.

A recorder killed with SIGKILL leaves NAME_0.mcap without summary or footer (and possibly a
torn last chunk), and no metadata.yaml. Recovery scans the file (rip_bag.scan), writes every
schema, channel, message and metadata record found in complete records to a new MCAP file
(fresh chunks, message indexes, summary, footer) beside it, renames it over the original and
writes metadata.yaml. A `rip_recovery` metadata record notes what happened. Only the torn
tail is lost: the open chunk the recorder had not flushed (at most its flush period of data).

A complete bag with its metadata.yaml is left alone. Do not recover a bag still being
recorded. Where there is no room for the copy (disk full), the partial copy is removed,
the original stays as it was, and `--output DIR` writes the recovered bag elsewhere.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Channel, Message, Metadata, Schema

from rip_bag import bag_metadata, layout
from rip_bag.bag_metadata import Topic
from rip_bag.errors import BagWriteError, CorruptBagError
from rip_bag.info import local_time
from rip_bag.reader import open_indexed
from rip_bag.scan import Scanner
from rip_bag.writer import BagWriter

RECOVERY_RECORD = 'rip_recovery'


@dataclass
class RecoveryReport:
    """What `recover` kept (messages per topic, log-time range in ns) and dropped."""

    mcap: Path
    already_complete: bool = False
    topics: dict[str, int] = field(default_factory=dict)
    start_ns: int = 0
    end_ns: int = 0
    chunks: int = 0
    metadata_records: int = 0
    dropped_bytes: int = 0
    orphan_messages: int = 0
    problem: str = ''

    @property
    def messages(self) -> int:
        return sum(self.topics.values())

    def format(self) -> str:
        if self.already_complete:
            return f'{self.mcap}: complete bag with metadata.yaml, nothing to recover'
        span = (self.end_ns - self.start_ns) / 1e9 if self.messages else 0.0
        lines = [f'recovered {self.mcap}',
                 f'  kept:    {self.messages} messages on {len(self.topics)} topics from '
                 f'{self.chunks} chunks, {span:.3f} s '
                 f'({local_time(self.start_ns)} .. {local_time(self.end_ns)}), '
                 f'{self.metadata_records} metadata records']
        lines += [f'    {name}: {count}' for name, count in sorted(self.topics.items())]
        lost = [f'{self.dropped_bytes} bytes after the last complete record'
                + (f' ({self.problem})' if self.problem else '')]
        if self.orphan_messages:
            lost.append(f'{self.orphan_messages} messages of channels never defined')
        lines.append('  dropped: ' + '; '.join(lost))
        return '\n'.join(lines)


def recover(path: str | Path, output: str | Path | None = None) -> RecoveryReport:
    """
    Recover the bag at `path` (bag directory or .mcap file); see the module doc.

    In place, or into the new bag directory `output` (the original untouched). BagWriteError
    when the recovered copy cannot be written (the original is left as it was).
    """
    paths = layout.resolve(path)
    scanner = Scanner(paths.mcap)
    report = RecoveryReport(paths.mcap)
    if output is None and paths.metadata.is_file() and _readable(paths.mcap):
        report.already_complete = True
        return report
    target = layout.new_bag(output) if output is not None else paths
    try:
        return _copy(scanner, target, output is None, report)
    except BagWriteError as exc:
        where = 'next to the bag' if output is None else f'into {output}'
        raise BagWriteError(f'cannot write the recovered copy {where} ({exc}); {paths.mcap} is '
                            'unchanged: free some space, or `rip bag recover BAG --output DIR` '
                            'on a disk with room') from None


def _copy(scanner, target, in_place: bool, report: RecoveryReport) -> RecoveryReport:
    schemas: dict[int, Schema] = {}
    channels: dict[int, int] = {}
    if not in_place:
        report.mcap = target.mcap
    with BagWriter(target, replace=in_place) as bag:
        for record in scanner.records():
            if isinstance(record, Message):
                channel = channels.get(record.channel_id)
                if channel is None:
                    report.orphan_messages += 1
                    continue
                bag.write(channel, record.data, record.log_time, record.publish_time,
                          record.sequence)
            elif isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel) and record.id not in channels:
                schema = schemas.get(record.schema_id)
                topic = Topic.from_channel(record.topic, schema.name if schema else '',
                                           record.metadata)
                channels[record.id] = bag.add_topic(topic,
                                                    schema.data.decode() if schema else None)
            elif isinstance(record, Metadata) and record.name != bag_metadata.ROSBAG2_RECORD:
                bag.add_metadata(record.name, record.metadata)
                report.metadata_records += 1
        report.chunks = scanner.chunks
        report.problem = '' if scanner.complete else scanner.problem
        report.dropped_bytes = scanner.file_size - scanner.valid_bytes
        report.topics = {t.name: t.message_count for t in bag.topics}
        report.start_ns, report.end_ns = bag.start_ns or 0, bag.end_ns
        bag.add_metadata(RECOVERY_RECORD, {
            'recovered_at_ns': time.time_ns(), 'problem': report.problem,
            'dropped_bytes': report.dropped_bytes, 'orphan_messages': report.orphan_messages})
    return report


def _readable(mcap: Path) -> bool:
    """Return True if the file has an intact summary (nothing to recover)."""
    with open(mcap, 'rb') as handle:
        try:
            open_indexed(mcap, handle)
        except CorruptBagError:
            return False
    return True
