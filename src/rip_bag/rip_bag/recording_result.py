# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""RecordingResult: where a finished recording is, and its per-topic table for the terminal."""

from __future__ import annotations

from dataclasses import dataclass

from rip_bag.layout import BagPaths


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
