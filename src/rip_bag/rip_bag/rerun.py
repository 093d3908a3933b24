"""Re-run the recorded controller on the recorded samples and compare the commands.

Steps the core (rip_controller.supervisor.Controller) exactly as the controller node did:
  params     ControllerParams from the bag's rip_params of /rip/controller, then `overrides`
             (a key given there ignores recorded changes to it); recorded /parameter_events
             of the controller after its rip_params record take effect at the first sample
             received (log time) after them, as the node applies a set at the next step
  samples    joint_states in log-time order (resends dropped by rip_bag.analysis);
             t = stamp [s], dt = stamp difference [s] (0 for the first)
  reference  as rip_bag.analysis.reference_indices (paired by stamp under sim time,
             else the latest by log time; zero before the first)
  modes      per sample: the rerun's mode after it against the latest recorded mode
             received before the next sample (the mode message may arrive a sample or two
             late: agreement just under 100 % is normal); and the whole transition sequence
  start      with autostart off, controller.start(t of the previous sample, 0 before any)
             before the first sample at which the recorded mode (latest by log time) has
             left IDLE
Pairing of commands with samples: when there are as many torque_cmd as processed samples, or
one fewer with none received after the last sample (its answer missed the recording when
the set stopped), the
node published one per sample in order ('index', always so in lock-step) and the k-th
command answers the k-th sample; otherwise ('log_time') each sample is answered by the
first command received after it and before the next sample, and unanswered samples are
not compared.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rip_bag.analysis import CONTROLLER, Recording, mode_indices, reference_indices
from rip_msgs.names import MODES

ROUND_OFF = 1e-9   # N m: commands closer than this count as equal


@dataclass
class RerunResult:
    samples: int            # processed samples
    compared: int
    pairing: str            # 'index' or 'log_time'
    max_abs_diff: float     # N m
    rms_diff: float         # N m
    differing: int          # |difference| > ROUND_OFF
    mode_agreement: float   # fraction of compared samples with the recorded mode after them
    same_transitions: bool  # the recorded controller/mode sequence is the rerun's
    overrides: dict

    @property
    def reproduced(self) -> bool:
        return self.compared > 0 and self.differing == 0

    def as_dict(self) -> dict:
        return {'samples': self.samples, 'compared': self.compared, 'pairing': self.pairing,
                'max_abs_diff_Nm': self.max_abs_diff, 'rms_diff_Nm': self.rms_diff,
                'differing': self.differing, 'mode_agreement': self.mode_agreement,
                'same_transitions': self.same_transitions,
                'overrides': self.overrides, 'reproduced': self.reproduced}

    def format(self) -> str:
        verdict = ('reproduced within round-off' if self.reproduced else
                   f'NOT reproduced: {self.differing} of {self.compared} commands differ '
                   f'by more than {ROUND_OFF:g} N m')
        return (f'samples processed  {self.samples}\n'
                f'commands compared  {self.compared} (paired by {self.pairing})\n'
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
            gains.update({n: v for n, v in values.items() if n in gain_keys and n not in overrides})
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
    if len(rec.command) == samples or last_unanswered:
        pairing, answered, command = 'index', np.arange(len(rec.command)), rec.command
    else:
        pairing = 'log_time'
        first = np.searchsorted(rec.command_log_ns, rec.sample_log_ns, side='right')
        following = np.append(rec.sample_log_ns[1:], np.iinfo(np.int64).max)
        ok = first < len(rec.command)
        ok[ok] = rec.command_log_ns[first[ok]] < following[ok]
        answered, command = np.nonzero(ok)[0], rec.command[first[ok]]
    diff = torque[answered] - command
    # the recorded mode after sample k: the latest mode message before the next sample
    after = np.append(rec.sample_log_ns[1:], np.iinfo(np.int64).max)
    recorded_mode = mode_indices(rec, after[answered])
    n = len(answered)
    return RerunResult(
        samples=samples, compared=n, pairing=pairing,
        max_abs_diff=float(np.max(np.abs(diff))) if n else float('nan'),
        rms_diff=float(np.sqrt(np.mean(diff ** 2))) if n else float('nan'),
        differing=int(np.sum(np.abs(diff) > ROUND_OFF)),
        mode_agreement=float(np.mean(mode[answered] == recorded_mode)) if n else float('nan'),
        same_transitions=same_transitions, overrides=overrides)

