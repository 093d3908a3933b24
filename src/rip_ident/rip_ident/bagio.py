# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A recorded experiment bag -> Recording (joint_states, the driver's volts, the phases).

driver/voltage (std_msgs/Float64, no stamp) is published by the driver right after each
joint_states: a sample's voltage is the one whose source timestamp (publish time) lies
between that joint_states' and the next one's; a sample without one gets NaN.

The driver stamps a sample when it reads the encoders: on time that is a few tens of
microseconds after the sample instant t_0 + k T, but a late cycle runs up to a period after
its instant (rip_driver.sample_clock), and the stamp clock (system time) drifts against the
loop's monotonic clock. The stamps are therefore put back on the sample grid (on_sample_grid);
the fit needs evenly spaced samples. The sim backend's state is exactly the one at t_k; on a
software-timed card a late sample's angles are read up to its lateness after t_k.

Instants the driver's clock skipped (a late cycle runs on the latest instant: the ones in
between are missed) are filled in when at most MAX_BRIDGE follow each other: the angles
linearly interpolated, the effort and the volts those of the sample after the gap (the
torque written last was held over the gap, and the voltage is its mean since the previous
cycle). Longer gaps stay gaps, which the fit works around, as it does for samples a recorder
lost in a bag without driver/voltage (the plant's), where the torque in between is unknown.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rip_core import linalg
from rip_ident.errors import RecordingError
from rip_ident.recording import Recording
from rip_msgs import names

JOINT_STATES = names.qualified(names.JOINT_STATES)
PHASE = names.qualified(names.IDENT_PHASE)
VOLTAGE = names.qualified(names.DRIVER_VOLTAGE)


def parse_phase(text: str) -> tuple[str, int]:
    """'<phase> <stamp ns>' -> (phase, stamp ns)."""
    name, _, stamp = text.partition(' ')
    return name, int(stamp)


def format_phase(name: str, stamp_ns: int) -> str:
    return f'{name} {int(stamp_ns)}'


def read_bag(path: str | Path) -> Recording:
    """Return the joint_states samples (stamp order, resent duplicates dropped) and the phases."""
    from rip_bag.errors import BagError
    from rip_bag.reader import BagReader
    from rip_msgs.convert import joint_state_to_tuple

    path = Path(path)
    if not path.exists():
        raise RecordingError(f'{path}: no such bag')

    rows, phases, volts = [], [], []
    try:
        with BagReader(path) as bag:
            if JOINT_STATES not in bag.topics:
                raise RecordingError(f'{path}: no {JOINT_STATES} topic in the bag (topics: '
                                     f'{", ".join(sorted(bag.topics)) or "none"})')
            wanted = [t for t in (JOINT_STATES, PHASE, VOLTAGE) if t in bag.topics]
            for raw, msg in bag.decoded(wanted):
                if raw.topic == JOINT_STATES:
                    stamp, state, effort = joint_state_to_tuple(msg)
                    rows.append((stamp, state[0], state[1], effort, raw.publish_time))
                elif raw.topic == VOLTAGE:
                    volts.append((raw.publish_time, msg.data))
                else:
                    try:
                        phases.append(parse_phase(msg.data))
                    except ValueError:
                        raise RecordingError(f'{path}: malformed {PHASE} message {msg.data!r}')
    except BagError as exc:
        raise RecordingError(f'{path}: {exc}') from exc
    if not rows:
        raise RecordingError(f'{path}: {JOINT_STATES} has no messages')
    a = np.array([r[1:4] for r in rows], dtype=float)
    stamps = np.array([r[0] for r in rows], dtype=np.int64)
    published = np.array([r[4] for r in rows], dtype=np.int64)
    order = np.argsort(stamps, kind='stable')
    a, stamps, published = a[order], stamps[order], published[order]
    keep = np.ones(len(stamps), dtype=bool)
    keep[1:] = np.diff(stamps) > 0
    a, stamps, published = a[keep], stamps[keep], published[keep]
    t0 = stamps[0]
    k, period, offset, unique = on_sample_grid((stamps - t0) * 1e-9)
    a, paired = a[unique], None
    if volts:   # the driver's recording: its gaps are instants its clock skipped
        paired = pair_volts(published[unique], volts)
        k, a, paired = bridge_missed(k, a, paired)
    t = offset + k * period
    seen = {}
    for name, stamp in sorted(phases, key=lambda p: p[1]):
        seen.setdefault(name, (stamp - t0) * 1e-9)
    return Recording(t, a[:, 0], a[:, 1], a[:, 2], sorted(seen.items(), key=lambda p: p[1]),
                     str(path), paired)


ON_TIME = 0.1   # a stamp within this fraction of a period after its instant is on time
MAX_BRIDGE = 3  # at most this many consecutive missed instants are filled in


def on_sample_grid(t: np.ndarray) -> tuple[np.ndarray, float, float, np.ndarray]:
    """
    Put stamps t [s] on a sample grid t_0 + k T.

    Returns (instant numbers k, period T [s], t_0 [s], indices of the samples kept) of stamps
    that lie at or up to a period after instants of the grid: each stamp goes to the
    latest instant at or before it (counted from the last on-time stamp, so a drift of the
    stamp clock does not add up); T and t_0 are then fitted to the on-time stamps. When two
    stamps land on one instant the first is kept.
    """
    period = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    regular = np.abs(np.diff(t) - period) < ON_TIME * period
    both = np.flatnonzero(regular[:-1] & regular[1:])
    first = int(both[0]) if len(both) else 0     # on time: a period to each of the next two
    k = np.zeros(len(t), dtype=np.int64)
    on_time = np.zeros(len(t), dtype=bool)
    on_time[first] = True
    ref_t, ref_k = t[first], 0
    for i in range(first - 1, -1, -1):           # the few before it, from it
        k[i] = int(np.floor((t[i] - ref_t) / period + 0.5 * ON_TIME))
    for i in range(first + 1, len(t)):
        x = (t[i] - ref_t) / period
        k[i] = ref_k + max(1, int(np.floor(x + 0.5 * ON_TIME)))
        if abs(x - round(x)) < ON_TIME:
            on_time[i] = True
            ref_t, ref_k = t[i], k[i]
    k -= k.min()
    offset = 0.0
    if on_time.sum() >= 2:
        period, offset = linalg.polyfit(k[on_time], t[on_time], 1)
    keep = np.flatnonzero(np.diff(k, prepend=-1) > 0)
    return k[keep], float(period), float(offset), keep


def bridge_missed(k: np.ndarray, columns: np.ndarray, volts: np.ndarray):
    """
    (k, columns, volts) with runs of at most MAX_BRIDGE missing instants filled in.

    The columns (q1, q2, effort) interpolated for the angles and taken from the sample after
    the gap for the effort, likewise the volts.
    """
    steps = np.diff(k)
    if not np.any((steps > 1) & (steps <= MAX_BRIDGE + 1)):
        return k, columns, volts
    full = np.concatenate([np.arange(k[i], k[i + 1]) if 1 < steps[i] <= MAX_BRIDGE + 1
                           else k[i:i + 1] for i in range(len(steps))] + [k[-1:]])
    after = np.searchsorted(k, full)
    out = columns[after].copy()
    for col in (0, 1):
        out[:, col] = np.interp(full, k, columns[:, col])
    return full, out, volts[after]


def pair_volts(published: np.ndarray, volts: list[tuple[int, float]]) -> np.ndarray:
    """
    Pair each joint_states sample (its publish times, ns, in order) with a driver/voltage.

    The one published after it and before the next one (within a median spacing after the
    last); NaN where there is none (a message the recorder lost).
    """
    v = np.array(sorted(volts))
    v_time = v[:, 0].astype(np.int64)
    spacing = int(np.median(np.diff(published))) if len(published) > 1 else 0
    until = np.append(published[1:], published[-1] + spacing)
    i = np.searchsorted(v_time, published)
    found = i < len(v_time)
    found[found] = v_time[i[found]] < until[found]
    out = np.full(len(published), np.nan)
    out[found] = v[i[found], 1]
    return out
