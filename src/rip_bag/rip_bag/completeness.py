"""Whether a bag holds everything its publishers sent: the check behind `rip bag info`,
`rip bag analyze` and `rip bag rerun`. No rclpy, no decoding.

From the bag alone (the recorder stores each message's publication sequence number as the
MCAP sequence), per topic that had exactly one publisher when it was subscribed (its
offered_qos_profiles list has one entry; /rosout and /parameter_events have many and are
not checked):
  late start  the first recorded sequence number is > 1: that many messages went out before
              the recorder's subscription had matched (for a latched topic: the earlier
              values; only the latest reached the recorder)
  gaps        jumps in the sequence numbers: messages lost on the way
Parameters: a rip_params record with an error (the node did not answer) means the analysis
and the rerun fall back to defaults for that node. And from the recorder's own report (rip_recording, written when it closes the bag): its lost
total; a bag without that report was not closed by its recorder (killed; `rip bag recover`
keeps what was flushed, up to flush_period_s before the end is missing).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from rip_bag.runinfo import PARAMS_RECORD
from rip_msgs import names

UNCHECKED = (names.ROSOUT, names.PARAMETER_EVENTS)
RECORDING_RECORD = 'rip_recording'   # written by rip_bag.recorder_node at close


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
    """The Completeness of an open BagReader (module doc)."""
    single = [n for n, t in sorted(reader.topics.items())
              if len(t.offered_qos) == 1 and n not in UNCHECKED]
    first: dict[str, int] = {}
    last: dict[str, int] = {}
    missing: dict[str, int] = {}
    for msg in reader.raw(single):
        seq, topic = msg.sequence, msg.topic
        if not seq:
            continue
        if topic not in first:
            first[topic] = seq
        elif seq > last[topic] + 1:
            missing[topic] = missing.get(topic, 0) + seq - last[topic] - 1
        last[topic] = max(seq, last.get(topic, 0))
    result = Completeness()
    for topic in single:
        if first.get(topic, 1) > 1:
            result.problems.append(f'{topic}: the first {first[topic] - 1} messages were '
                                   'published before the recorder had subscribed')
        if missing.get(topic):
            result.problems.append(f'{topic}: {missing[topic]} messages missing (gaps in the '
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
