# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip bag info`: what a bag holds, from its summary (no message is decoded).

Reports duration, start and end (local time and ns since the Unix epoch), file size, and per
topic its type, message count, mean rate in Hz - (count - 1) over the topic's first-to-last
span, or count over the bag's duration when its messages came in a burst shorter than half
the bag (latched or replayed samples) - and the QoS its publishers offered; plus the run
facts of the 'rip_run' record when present, and whether the recording misses data
(rip_bag.completeness: late start, sequence gaps, the recorder's loss report). A truncated
file (recorder killed) raises TruncatedBagError stating what `rip bag recover` would keep.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from mcap.records import Message

from rip_bag import layout, qos
from rip_bag.bag_metadata import Topic
from rip_bag.completeness import Completeness, check
from rip_bag.errors import TruncatedBagError
from rip_bag.reader import BagReader
from rip_bag.runinfo import RUN_RECORD
from rip_bag.scan import Scanner


@dataclass
class BagInfo:
    mcap: Path
    file_size: int
    start_ns: int
    end_ns: int
    message_count: int
    topics: list[Topic]
    rates_hz: dict[str, float]
    run: dict[str, str] = field(default_factory=dict)
    has_metadata_yaml: bool = True
    completeness: Completeness | None = None

    @property
    def duration_s(self) -> float:
        return (self.end_ns - self.start_ns) / 1e9 if self.message_count else 0.0


def bag_info(path: str | Path) -> BagInfo:
    """
    Return the facts above for the bag at `path` (directory or .mcap).

    BagError if unreadable.
    """
    paths = layout.resolve(path)
    try:
        reader = BagReader(paths.mcap)
    except TruncatedBagError:
        raise _truncated(paths) from None
    with reader:
        runs = [data for name, data in reader.metadata() if name == RUN_RECORD]
        topics = sorted(reader.topics.values(), key=lambda t: t.name)
        return BagInfo(paths.mcap, reader.file_size, reader.start_ns, reader.end_ns,
                       reader.message_count, topics, {t.name: _rate(reader, t) for t in topics},
                       runs[0] if runs else {}, paths.metadata.is_file(), check(reader))


def _rate(reader: BagReader, topic: Topic) -> float:
    """Mean rate in Hz, see the module doc; 0 without messages."""
    bag_s = (reader.end_ns - reader.start_ns) / 1e9
    times = reader.time_range(topic.name)
    if times is None or bag_s <= 0:
        return 0.0
    span_s = (times[1] - times[0]) / 1e9
    if topic.message_count > 1 and span_s >= 0.5 * bag_s:
        return (topic.message_count - 1) / span_s
    return topic.message_count / bag_s


def _truncated(paths: layout.BagPaths) -> TruncatedBagError:
    scanner = Scanner(paths.mcap)
    times = [r.log_time for r in scanner.records() if isinstance(r, Message)]
    span = f', {(max(times) - min(times)) / 1e9:.3f} s' if times else ''
    return TruncatedBagError(
        f'{paths.mcap} is truncated ({scanner.problem}): the recording was not closed; '
        f'{len(times)} messages in {scanner.chunks} complete chunks{span} are recoverable '
        f'with `rip bag recover {paths.directory}`')


def local_time(ns: int) -> str:
    """Return ns since the Unix epoch as local 'YYYY-MM-DD HH:MM:SS.mmm'."""
    return (time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(ns // 10**9))
            + f'.{ns % 10**9 // 10**6:03d}')


def _size(n: float) -> str:
    if n < 1024:
        return f'{n:.0f} B'
    for unit in ('KiB', 'MiB', 'GiB'):
        n /= 1024
        if n < 1024:
            break
    return f'{n:.1f} {unit}'


def format_info(info: BagInfo) -> str:
    """Return the `rip bag info` text."""
    lines = [f'file:       {info.mcap} ({_size(info.file_size)})'
             + ('' if info.has_metadata_yaml else ', no metadata.yaml'),
             f'duration:   {info.duration_s:.3f} s',
             f'start:      {local_time(info.start_ns)} ({info.start_ns} ns)',
             f'end:        {local_time(info.end_ns)} ({info.end_ns} ns)',
             f'messages:   {info.message_count}']
    if info.run:
        run = info.run
        lines.append(f"recorded:   on {run.get('hostname', '?')}, revision "
                     f"{run.get('git_revision', '?')}, by `{run.get('command', '?')}`")
    lines.append(f'topics:     {len(info.topics)}')
    width_name = max((len(t.name) for t in info.topics), default=0)
    width_type = max((len(t.type) for t in info.topics), default=0)
    for t in info.topics:
        lines.append(f'  {t.name:<{width_name}}  {t.type:<{width_type}}  '
                     f'{t.message_count:>8} msgs  {info.rates_hz[t.name]:>8.1f} Hz  '
                     f'{qos.summary(t.offered_qos)}')
    if info.completeness is not None:
        lines.append(info.completeness.format())
    return '\n'.join(lines)
