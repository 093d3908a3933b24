# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A recorded run as the analysis core sees it: series, events, loop timing, metrics.

A Recording holds the loop topics of one run as arrays (rip_studies.loop_topics.read_recording
reads them from a bag); everything here is numpy on it, no ROS. Alignment rules, all on the
joint_states samples (one row per sample, in log-time order; a sample whose stamp is not
newer than an earlier one - a lock-step resend - is not in the Recording, as the controller
node ignores it):

  time       stamp - first stamp [s]
  q1 .. dq2  the sample's state; torque = its effort[0], the torque applied *before* it [N m]
  q_d        paired (the controller ran on sim time): the reference point whose time is
             within names.MATCH_TOLERANCE_NS of the stamp; otherwise, and for a stamp without a
             point, the latest reference by log time at the sample's log time (0 before the
             first), in real time carried forward from its log time to the sample's
             (rip_controller.carry.carry_reference) - the controller node's own rules
  mode       the mode after the controller's step on the sample (mode_after_samples:
             exact in lock-step, else the latest mode received before the next sample)
  y .. Wg_norm   the latest diagnostic by log time, NaN before the first

Events: parameter changes from /parameter_events (changed and new parameters), labelled
'<node> <name>=<value>', at log time - first sample's log time [s].
Loop timing: from the stamps (period p50/p99/max, jitter = std of the period, gaps longer
than 1.5 median periods) and command coverage = torque_cmd count / joint_states count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rip_controller.carry import carry_reference
from rip_msgs import names
from rip_studies.metrics import run_metrics

CONTROLLER = f'{names.NAMESPACE}/{names.CONTROLLER_NODE}'
PLANT = f'{names.NAMESPACE}/{names.PLANT_NODE}'
GAP_FACTOR = 1.5            # a period longer than this many median periods is a gap
DEFAULT_U_MAX = 1.0         # N m, when the run has no controller parameters


@dataclass
class ParameterChange:
    log_ns: int
    node: str
    values: dict[str, object]


@dataclass
class Recording:
    """The loop topics of one run; times in ns, arrays in log-time order."""

    sample_log_ns: np.ndarray      # joint_states receive times
    stamp_ns: np.ndarray
    state: np.ndarray              # (n, 4) q1, q2, dq1, dq2 [rad, rad/s]
    effort: np.ndarray             # applied arm torque [N m]
    reference_log_ns: np.ndarray
    reference_ns: np.ndarray       # the time each point is for
    reference: np.ndarray          # (m, 3) q_d, q_d', q_d''
    command_log_ns: np.ndarray
    command: np.ndarray            # torque_cmd [N m]
    mode_log_ns: np.ndarray
    mode: list[str]
    diagnostics: dict[str, tuple[np.ndarray, np.ndarray]]   # name: (log_ns, value)
    changes: list[ParameterChange]
    params: dict[str, tuple[int, dict[str, object]]]        # node: (record time ns, flat)
    resent: int = 0                # joint_states dropped: stamp not newer than an earlier one
    command_publish_ns: np.ndarray | None = None   # source timestamps of torque_cmd, mode
    mode_publish_ns: np.ndarray | None = None

    @property
    def lockstep(self) -> bool:
        """Whether the plant ran in lock-step (one sample per command, stamps k T from 0)."""
        return bool(self.params.get(PLANT, (0, {}))[1].get('lockstep', False))

    @property
    def paired(self) -> bool:
        """Whether the controller paired references by stamp (it ran on sim time)."""
        return bool(self.params.get(CONTROLLER, (0, {}))[1].get('use_sim_time', False))


def latest_index(log_ns: np.ndarray, at_ns: np.ndarray) -> np.ndarray:
    """Index of the latest of `log_ns` (sorted) at or before each of `at_ns`; -1 before any."""
    return np.searchsorted(log_ns, at_ns, side='right') - 1


def paired_index(point_ns: np.ndarray, stamp_ns: np.ndarray) -> np.ndarray:
    """Index of a point whose time is within names.MATCH_TOLERANCE_NS of each stamp, else -1."""
    if not len(point_ns):
        return np.full(len(stamp_ns), -1)
    order = np.argsort(point_ns, kind='stable')
    sorted_ns = point_ns[order]
    pos = np.clip(np.searchsorted(sorted_ns, stamp_ns), 0, len(sorted_ns) - 1)
    best = pos.copy()
    left = np.clip(pos - 1, 0, None)
    closer = np.abs(sorted_ns[left] - stamp_ns) < np.abs(sorted_ns[pos] - stamp_ns)
    best[closer] = left[closer]
    ok = np.abs(sorted_ns[best] - stamp_ns) <= names.MATCH_TOLERANCE_NS
    return np.where(ok, order[best], -1)


def reference_indices(rec: Recording) -> np.ndarray:
    """Return the reference row each sample met (rules in the module doc); -1 = zero reference."""
    index = latest_index(rec.reference_log_ns, rec.sample_log_ns)
    if rec.paired:
        exact = paired_index(rec.reference_ns, rec.stamp_ns)
        index = np.where(exact >= 0, exact, index)
    return index


def _latest(values: np.ndarray, log_ns: np.ndarray, at_ns: np.ndarray, before) -> np.ndarray:
    index = latest_index(log_ns, at_ns)
    return np.where(index >= 0, values[np.clip(index, 0, None)] if len(values) else before, before)


def mode_indices(rec: Recording, at_ns: np.ndarray) -> np.ndarray:
    """Index into names.MODES of the latest recorded mode at each of `at_ns` (IDLE before)."""
    codes = np.array([names.MODES.index(m) for m in rec.mode], dtype=float)
    return _latest(codes, rec.mode_log_ns, at_ns, 0.0)


def mode_after_samples(rec: Recording) -> np.ndarray:
    """
    Index into names.MODES of the controller's mode after its step on each sample.

    Lock-step with one recorded command per sample (the k-th answers sample k): the
    controller steps one sample at a time and publishes a changed mode right after that
    sample's command, so the mode after sample k is the latest mode message published
    (source timestamp, one clock: the controller's) before the command for sample k + 1;
    the latest of all after the last sample. Exact, whatever order the recorder received
    the topics in. Otherwise: the latest mode received before the next sample (log time;
    one or a few samples late).
    """
    n = len(rec.stamp_ns)
    codes = np.array([names.MODES.index(m) for m in rec.mode], dtype=float)
    one_per_sample = (rec.command_publish_ns is not None and len(rec.command) in (n, n - 1)
                      and rec.mode_publish_ns is not None)
    if rec.lockstep and n and one_per_sample:
        bound = np.append(rec.command_publish_ns[1:n], np.iinfo(np.int64).max)
        if len(bound) < n:
            bound = np.append(bound, np.iinfo(np.int64).max)
        index = np.searchsorted(rec.mode_publish_ns, bound, side='left') - 1
        return np.where(index >= 0, codes[np.clip(index, 0, None)] if len(codes) else 0.0, 0.0)
    after = np.append(rec.sample_log_ns[1:], np.iinfo(np.int64).max)
    return mode_indices(rec, after)


def series(rec: Recording) -> dict[str, np.ndarray]:
    """Return the run's SERIES_FIELDS (rip_controller.closed_loop), one row per sample."""
    ref = reference_indices(rec)
    q_d = np.zeros(len(ref))
    if len(rec.reference):
        row = np.clip(ref, 0, None)
        if rec.paired:
            q_d = rec.reference[row, 0]
        else:   # real time: carried to the sample as the controller carries it
            q_d = carry_reference(rec.reference[row].T,
                                  rec.sample_log_ns - rec.reference_log_ns[row])[0]
        q_d = np.where(ref >= 0, q_d, 0.0)
    out = {'time': (rec.stamp_ns - (rec.stamp_ns[0] if len(rec.stamp_ns) else 0)) / 1e9}
    for i, name in enumerate(('q1', 'q2', 'dq1', 'dq2')):
        out[name] = rec.state[:, i]
    out.update(q_d=q_d, torque=rec.effort, mode=mode_after_samples(rec))
    for name, (log_ns, values) in rec.diagnostics.items():
        out[name] = _latest(values, log_ns, rec.sample_log_ns, np.nan)
    return out


def events(rec: Recording) -> list[tuple[float, str]]:
    """(time [s] relative to the first sample, label) of the parameter changes in the run."""
    if not len(rec.sample_log_ns):
        return []
    first = rec.sample_log_ns[0]
    return [((c.log_ns - first) / 1e9, f'{c.node.rsplit("/", 1)[-1]} {k}={v}')
            for c in rec.changes if c.log_ns >= first for k, v in c.values.items()]


def loop_timing(rec: Recording) -> dict:
    """Sample period statistics [s] from the stamps and the command coverage [1]."""
    period = np.diff(rec.stamp_ns) / 1e9
    out = {'samples': int(len(rec.stamp_ns)), 'resent_samples': rec.resent,
           'commands': int(len(rec.command)),
           'command_coverage': len(rec.command) / len(rec.stamp_ns) if len(rec.stamp_ns) else None}
    if len(period):
        p50 = float(np.median(period))
        out.update(period_p50_s=p50, period_p99_s=float(np.percentile(period, 99)),
                   period_max_s=float(period.max()), jitter_s=float(period.std()),
                   gaps=int(np.sum(period > GAP_FACTOR * p50)))
    return out


def recording_problems(rec: Recording) -> list[str]:
    """
    Return what the loop topics show missing (rip_bag.completeness covers the sequence numbers).

    In lock-step, samples missing from the stamps (sample 0 at t = 0, one every period); any
    set-up, samples without a recorded command (the last one may miss its answer).
    """
    problems = []
    n = len(rec.stamp_ns)
    if rec.lockstep and n:
        period = int(np.median(np.diff(rec.stamp_ns))) if n > 1 else 0
        if rec.stamp_ns[0] != 0:
            problems.append(f'joint_states: the first sample is at t = {rec.stamp_ns[0] / 1e9:g} '
                            's, not at the lock-step start t = 0')
        if period and (rec.stamp_ns[-1] - rec.stamp_ns[0]) // period + 1 > n:
            missing = (rec.stamp_ns[-1] - rec.stamp_ns[0]) // period + 1 - n
            problems.append(f'joint_states: {missing} samples missing (gaps in the stamps)')
    if n and len(rec.command) < n - 1:
        problems.append(f'torque_cmd: {len(rec.command)} commands recorded for {n} samples')
    return problems


def u_max(rec: Recording) -> float:
    """Return the recorded controller's u_max [N m], DEFAULT_U_MAX without its parameters."""
    return float(rec.params.get(CONTROLLER, (0, {}))[1].get('u_max', DEFAULT_U_MAX))


def analyze(rec: Recording, score_from: float = 0.0) -> dict:
    """run_metrics of the series plus the loop timing block (JSON-ready but for NaN)."""
    if not len(rec.stamp_ns):
        return {'loop_timing': loop_timing(rec)}
    return {**run_metrics(series(rec), score_from, u_max(rec)).as_dict(), 'u_max_Nm': u_max(rec),
            'loop_timing': loop_timing(rec),
            'parameter_changes': [{'time_s': t, 'change': label} for t, label in events(rec)]}
