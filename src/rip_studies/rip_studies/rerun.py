# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Re-run the recorded controller on the recorded samples and compare the commands.

Steps the core (rip_controller.supervisor.Controller) exactly as the controller node did:
  params     ControllerParams from the bag's rip_params of /rip/controller, then `overrides`
             (a key given there ignores recorded changes to it); recorded /parameter_events
             of the controller after its rip_params record take effect at the first sample
             received (log time) after them, as the node applies a set at the next step
  samples    joint_states in log-time order (resends dropped by rip_studies.loop_topics);
             t = stamp [s], dt = stamp difference [s] (0 for the first)
  reference  as rip_studies.recorded_run.reference_indices (paired by stamp under sim
             time, else the latest by log time; zero before the first)
  modes      per sample: the rerun's mode after it against the recorded one
             (rip_studies.recorded_run.mode_after_samples: exact in lock-step; otherwise the
             mode message may arrive a sample or two late and agreement just under 100 % is
             normal); and the whole transition sequence
  start      with autostart off, controller.start(t of the previous sample, 0 before any)
             before the first sample at which the recorded mode (latest by log time) has
             left IDLE
Pairing of commands with samples, never by the recorder's receive order across topics:
  'effort'    lock-step bags (the plant's lockstep parameter): the plant reports the torque
              it applied after sample k in effort[0] of sample k + 1, which is the answer to
              sample k clamped to the plant's torque_limit; the rerun's command, clamped the
              same way, is compared with it for every pair of consecutive samples (the last
              sample's answer is in no sample). torque_cmd itself is not needed.
  'index'     otherwise, when there are as many torque_cmd as processed samples, or one
              fewer with none received after the last sample: the k-th command answers the
              k-th sample (one per sample in order)
  'log_time'  otherwise each sample is answered by the first command received after it and
              before the next sample; unanswered samples are not compared
Reproduced: every expected pair compared (effort: samples - 1, none missing from the stamps),
none differs by more than ROUND_OFF, and the recorded mode transitions are the rerun's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rip_msgs.names import MODES
from rip_studies.recorded_run import (CONTROLLER, PLANT, Recording, mode_after_samples,
                                      mode_indices, reference_indices)

ROUND_OFF = 1e-9   # N m: commands closer than this count as equal


@dataclass
class RerunResult:
    samples: int            # processed samples
    compared: int
    pairing: str            # 'effort', 'index' or 'log_time'
    expected: int           # comparisons a complete recording gives
    max_abs_diff: float     # N m
    rms_diff: float         # N m
    differing: int          # |difference| > ROUND_OFF
    mode_agreement: float   # fraction of compared samples with the recorded mode after them
    same_transitions: bool  # the recorded controller/mode sequence is the rerun's
    overrides: dict

    @property
    def reproduced(self) -> bool:
        return (self.compared > 0 and self.compared == self.expected and self.differing == 0
                and self.same_transitions)

    def as_dict(self) -> dict:
        return {'samples': self.samples, 'compared': self.compared, 'pairing': self.pairing,
                'expected': self.expected,
                'max_abs_diff_Nm': self.max_abs_diff, 'rms_diff_Nm': self.rms_diff,
                'differing': self.differing, 'mode_agreement': self.mode_agreement,
                'same_transitions': self.same_transitions,
                'overrides': self.overrides, 'reproduced': self.reproduced}

    def format(self) -> str:
        reasons = ([f'{self.differing} of {self.compared} commands differ by more than '
                    f'{ROUND_OFF:g} N m'] if self.differing else [])
        if self.compared < self.expected:
            reasons.append(f'only {self.compared} of {self.expected} samples could be compared '
                           '(the recording misses data)')
        if not self.same_transitions:
            reasons.append('the mode transitions differ')
        verdict = ('reproduced within round-off' if self.reproduced else
                   'NOT reproduced: ' + '; '.join(reasons or ['nothing to compare']))
        return (f'samples processed  {self.samples}\n'
                f'commands compared  {self.compared} of {self.expected} (paired by '
                f'{self.pairing})\n'
                f'max |difference|   {self.max_abs_diff:.3e} N m\n'
                f'rms difference     {self.rms_diff:.3e} N m\n'
                f'differing > {ROUND_OFF:g}  {self.differing}\n'
                f'mode agreement     {100 * self.mode_agreement:.2f} % of samples (the '
                f'recorded mode as received), transitions '
                f'{"the same" if self.same_transitions else "DIFFERENT"}\n{verdict}')


def rerun(rec: Recording, overrides: dict[str, object] | None = None) -> RerunResult:
    """Step the controller over `rec` and compare with its torque_cmd (rules above)."""
    from rip_controller.gains import ControllerParams
    from rip_controller.supervisor import Controller, Mode

    overrides = dict(overrides or {})
    record_ns, recorded = rec.params.get(CONTROLLER, (0, {}))
    gain_keys = set(ControllerParams().flat())   # the node's own parameters are not gains
    params = ControllerParams().with_values(
        **{k: v for k, v in {**recorded, **overrides}.items() if k in gain_keys})
    controller = Controller(params, autostart=bool(recorded.get('autostart', True)))
    changes = [c for c in rec.changes if c.node == CONTROLLER and c.log_ns > record_ns]
    recorded_mode = mode_indices(rec, rec.sample_log_ns)
    ref = reference_indices(rec)
    torques, modes = [], []
    last = None
    for k in range(len(rec.stamp_ns)):
        log_ns, stamp = int(rec.sample_log_ns[k]), int(rec.stamp_ns[k])
        gains = {}
        while changes and changes[0].log_ns < log_ns:
            values = changes.pop(0).values
            gains.update({n: v for n, v in values.items()
                          if n in gain_keys and n not in overrides})
            if 'autostart' in values:
                controller.autostart = bool(values['autostart'])
        if gains:
            controller.set_params(controller.params.with_values(**gains))
        if (not controller.autostart and controller.mode is Mode.IDLE
                and recorded_mode[k] != MODES.index('IDLE')):
            controller.start((last or 0) / 1e9)   # the node's _now_s()
        reference = tuple(rec.reference[ref[k]]) if ref[k] >= 0 else (0.0, 0.0, 0.0)
        dt = 0.0 if last is None else (stamp - last) / 1e9
        out = controller.step(stamp / 1e9, tuple(rec.state[k]), reference, dt,
                              float(rec.effort[k]))
        last = stamp
        torques.append(out.torque)
        modes.append(out.mode.index)
    sequence = [Mode.IDLE.value] + [tr.target.value for tr in controller.transitions]
    return _compare(rec, np.array(torques), np.array(modes), sequence == rec.mode, overrides)


def _compare(rec: Recording, torque: np.ndarray, mode: np.ndarray, same_transitions: bool,
             overrides: dict) -> RerunResult:
    samples = len(torque)
    last_unanswered = (len(rec.command) == samples - 1 and samples > 1
                       and rec.command_log_ns[-1] < rec.sample_log_ns[-1])
    expected = samples
    if rec.lockstep and samples > 1:
        pairing, expected = 'effort', samples - 1
        steps = np.diff(rec.stamp_ns)
        answered = np.nonzero(steps == np.median(steps))[0]   # consecutive samples only
        command = rec.effort[answered + 1]
        limit = float(rec.params[PLANT][1].get('torque_limit', np.inf))
        torque = np.clip(torque, -limit, limit)
    elif len(rec.command) == samples or last_unanswered:
        pairing, answered, command = 'index', np.arange(len(rec.command)), rec.command
        expected = len(rec.command)
    else:
        pairing = 'log_time'
        first = np.searchsorted(rec.command_log_ns, rec.sample_log_ns, side='right')
        following = np.append(rec.sample_log_ns[1:], np.iinfo(np.int64).max)
        ok = first < len(rec.command)
        ok[ok] = rec.command_log_ns[first[ok]] < following[ok]
        answered, command = np.nonzero(ok)[0], rec.command[first[ok]]
    diff = torque[answered] - command
    recorded_mode = mode_after_samples(rec)[answered]
    n = len(answered)
    return RerunResult(
        samples=samples, compared=n, pairing=pairing, expected=expected,
        max_abs_diff=float(np.max(np.abs(diff))) if n else float('nan'),
        rms_diff=float(np.sqrt(np.mean(diff ** 2))) if n else float('nan'),
        differing=int(np.sum(np.abs(diff) > ROUND_OFF)),
        mode_agreement=float(np.mean(mode[answered] == recorded_mode)) if n else float('nan'),
        same_transitions=same_transitions, overrides=overrides)
