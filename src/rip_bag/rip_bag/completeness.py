# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Whether a bag holds everything its publishers sent.

The check behind `rip bag info`, `rip bag analyze` and `rip bag rerun`. No rclpy, no decoding.

From the bag alone (the recorder stores each message's publication sequence number as the
MCAP sequence), per topic that had exactly one publisher when it was subscribed (its
offered_qos_profiles list has one entry; /rosout and /parameter_events have many and are
not checked; read as columns, BagReader.columns):
  late start  the first recorded sequence number is > 1: that many messages went out before
              the recorder's subscription had matched (for a latched topic: the earlier
              values; only the latest reached the recorder)
  gaps        jumps in the sequence numbers: messages lost on the way
Parameters: a rip_params record with an error (the node did not answer) means the analysis
and the rerun fall back to defaults for that node. And from the recorder's own report
(rip_recording, written when it closes the bag): its lost total; a bag without that report
was not closed by its recorder (killed; `rip bag recover` keeps what was flushed, up to
flush_period_s before the end is missing).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rip_bag.runinfo import PARAMS_RECORD
from rip_msgs import names

UNCHECKED = (names.ROSOUT, names.PARAMETER_EVENTS)
RECORDING_RECORD = 'rip_recording'   # written by rip_bag.recorder at close


@dataclass
class Completeness:
    problems: list[str] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return not self.problems

    def as_dict(self) -> dict:
        return {'complete': self.complete, 'problems': list(self.problems)}

    def format(self) -> str:
        if self.complete:
            return 'complete:   yes (every checked topic from its first message, no gaps)'
        return '\n'.join(['INCOMPLETE: this recording misses data'] +
                         [f'  - {p}' for p in self.problems])


def check(reader) -> Completeness:
    """Return the Completeness of an open BagReader (module doc)."""
    single = [n for n, t in sorted(reader.topics.items())
              if len(t.offered_qos) == 1 and n not in UNCHECKED]
    result = Completeness()
    for topic, columns in reader.columns(single).items():
        seq = columns.sequence[columns.sequence != 0]   # in log-time order; 0 = not recorded
        if not len(seq):
            continue
        jumps = seq[1:] - np.maximum.accumulate(seq)[:-1] - 1   # past the highest so far
        missing = int(jumps[jumps > 0].sum())
        if seq[0] > 1:
            result.problems.append(f'{topic}: the first {seq[0] - 1} messages were '
                                   'published before the recorder had subscribed')
        if missing:
            result.problems.append(f'{topic}: {missing} messages missing (gaps in the '
                                   'publication sequence)')
    records = reader.metadata()
    for name, data in records:
        if name == PARAMS_RECORD and data.get('error'):
            result.problems.append(f'no parameters of {data.get("node", "?")} recorded '
                                   f'({data["error"]}): analysis and rerun assume defaults')
    reports = [data for name, data in records if name == RECORDING_RECORD]
    if not reports:
        result.problems.append('no recorder report: the recorder did not close this bag '
                               '(killed or cut off); the last flush period may be missing')
    elif int(reports[-1].get('lost_total', '0') or 0) > 0:
        result.problems.append(f'the recorder reported {reports[-1]["lost_total"]} lost '
                               'messages')
    return result
