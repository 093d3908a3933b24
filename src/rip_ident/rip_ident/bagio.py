"""A recorded experiment bag -> Recording (joint_states and the experiment's phases)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rip_ident.errors import RecordingError
from rip_ident.recording import Recording
from rip_msgs import names

JOINT_STATES = names.qualified(names.JOINT_STATES)
PHASE = names.qualified(names.IDENT_PHASE)


def parse_phase(text: str) -> tuple[str, int]:
    """'<phase> <stamp ns>' -> (phase, stamp ns)."""
    name, _, stamp = text.partition(' ')
    return name, int(stamp)


def format_phase(name: str, stamp_ns: int) -> str:
    return f'{name} {int(stamp_ns)}'


def read_bag(path: str | Path) -> Recording:
    """The joint_states samples (stamp order, resent duplicates dropped) and the phases."""
    from rip_bag.errors import BagError
    from rip_bag.reader import BagReader

    path = Path(path)
    if not path.exists():
        raise RecordingError(f'{path}: no such bag')
    rows, phases = [], []
    try:
        with BagReader(path) as bag:
            if JOINT_STATES not in bag.topics:
                raise RecordingError(f'{path}: no {JOINT_STATES} topic in the bag (topics: '
                                     f'{", ".join(sorted(bag.topics)) or "none"})')
            wanted = [JOINT_STATES] + ([PHASE] if PHASE in bag.topics else [])
            for topic, _, value in bag.tuples(wanted):
                if topic == JOINT_STATES:
                    stamp, state, effort = value
                    rows.append((stamp, state[0], state[1], effort))
                else:
                    try:
                        phases.append(parse_phase(value))
                    except ValueError:
                        raise RecordingError(f'{path}: malformed {PHASE} message {value!r}')
    except BagError as exc:
        raise RecordingError(f'{path}: {exc}') from exc
    if not rows:
        raise RecordingError(f'{path}: {JOINT_STATES} has no messages')
    a = np.array(rows, dtype=float)
    stamps = np.array([r[0] for r in rows], dtype=np.int64)
    order = np.argsort(stamps, kind='stable')
    a, stamps = a[order], stamps[order]
    keep = np.ones(len(stamps), dtype=bool)
    keep[1:] = np.diff(stamps) > 0
    a, stamps = a[keep], stamps[keep]
    t0 = stamps[0]
    t = (stamps - t0) * 1e-9
    seen = {}
    for name, stamp in sorted(phases, key=lambda p: p[1]):
        seen.setdefault(name, (stamp - t0) * 1e-9)
    return Recording(t, a[:, 1], a[:, 2], a[:, 3], sorted(seen.items(), key=lambda p: p[1]),
                     str(path))
