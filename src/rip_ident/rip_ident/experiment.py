# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The identification experiment as a pure state machine: measured state in, arm torque out.

One sample at a time, `IdentExperiment.step(t, (q1, q2, dq1, dq2))` returns the arm torque
[N m] for the next period. The node (rip_ident.experiment_node) and the headless runner
(rip_ident.headless) both drive this very class, so the tests that run it on many seeded
plants test the logic the rig runs.

Phases (PHASES, in order; `phase` names the current one, `events` lists (name, start time)):

  settle          zero torque with both joints at rest: the fit reads the sensors' noise
                  here (start with the pendulum hanging still)
  pump            arm torque -pump_gain cos(q2) q2' (clipped to +-pump_torque) plus a weak
                  centring (pump_centre_kp/kd, well below the pendulum's frequency, so that
                  the arm's acceleration stays in phase with the torque): the arm's
                  acceleration acts on the pendulum through -P3 cos q2 and so drives it in
                  phase with its velocity - resonant pumping at whatever the rig's natural
                  frequency is - until the pendulum swings swing_amplitude from hanging
  free_swing      the arm held at q1_0 (PD) while the pendulum swings freely:    P3, P4, P5, P7
  arm_excitation  chirp torque (chirp_f0 -> chirp_f1 Hz, exponential sweep, amplitude
                  excitation_torque) plus a soft centring PD, the pendulum hanging down
                  and kept swinging about swing_amplitude by the pumping law (pumping
                  below it, damping above; the terms of P2 need sin q2 far from 0 while the
                  arm moves): P1, P2, P6
  damp            torque +pump_gain cos(q2) q2': the pumping law taking energy out, until the
                  pendulum hangs nearly still (or damp_time runs out)
  validation      a multisine torque with the same centring, held out of the fit
  stop            the PD loop brings the arm back to q1_0 and to rest
  done            zero torque from here on

Safety by construction: every torque is clipped to +-torque_limit (keep it at or below the
plant's / driver's limit), and an arm angle beyond arm_limit from q1_0 ends the excitation at
once (phase stop, `aborted` says why). The driver's own arm_soft_limit stays in force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from rip_core.params import param
from rip_ident.errors import IdentParameterError

PHASES = ('settle', 'pump', 'free_swing', 'arm_excitation', 'damp', 'validation', 'stop',
          'done')
FIT_PHASES = ('settle', 'pump', 'free_swing', 'arm_excitation', 'damp')
HELD_OUT_PHASE = 'validation'
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ExperimentConfig:
    """Durations [s], gains and amplitudes of the experiment; all validated on construction."""

    torque_limit: float = param(0.8, '|u| never exceeds it', 'N m', 0.0, read_only=True)
    arm_limit: float = param(2.0, 'arm angle from the start angle q1_0 beyond which the '
                             'experiment stops', 'rad', 0.0, read_only=True)
    hold_kp: float = param(4.0, 'PD position loop of the arm: stiffness', 'N m/rad', 0.0,
                           read_only=True)
    hold_kd: float = param(0.3, 'PD position loop of the arm: damping', 'N m s/rad', 0.0,
                           read_only=True)
    settle_time: float = param(1.0, 'hold at the start', 's', 0.0, read_only=True)
    pump_gain: float = param(0.1, 'arm torque per pendulum velocity while pumping',
                             'N m s/rad', 0.0, read_only=True)
    pump_torque: float = param(0.5, 'clip of the pumping torque', 'N m', 0.0, read_only=True)
    pump_centre_kp: float = param(0.3, 'weak centring of the arm while pumping and damping: '
                                  'stiffness', 'N m/rad', 0.0, read_only=True)
    pump_centre_kd: float = param(0.05, 'weak centring of the arm while pumping and damping: '
                                  'damping', 'N m s/rad', 0.0, read_only=True)
    swing_amplitude: float = param(1.2, 'swing from hanging at which pumping ends', 'rad', 0.0,
                                   read_only=True)
    pump_time: float = param(10.0, 'pumping at most this long', 's', 0.0, read_only=True)
    free_swing_time: float = param(15.0, 'free swing', 's', 0.0, read_only=True)
    damp_time: float = param(10.0, 'damping at most this long', 's', 0.0, read_only=True)
    damp_amplitude: float = param(0.05, 'damping ends below this swing', 'rad', 0.0,
                                  read_only=True)
    excitation_torque: float = param(0.4, 'chirp amplitude of the arm excitation', 'N m', 0.0,
                                     read_only=True)
    chirp_f0: float = param(0.2, 'chirp start frequency', 'Hz', 0.0, read_only=True)
    chirp_f1: float = param(3.0, 'chirp end frequency', 'Hz', 0.0, read_only=True)
    excitation_time: float = param(30.0, 'arm excitation (chirp)', 's', 0.0, read_only=True)
    centre_kp: float = param(1.5, 'soft centring of the arm during the excitation: '
                             'stiffness', 'N m/rad', 0.0, read_only=True)
    centre_kd: float = param(0.15, 'soft centring of the arm during the excitation: '
                             'damping', 'N m s/rad', 0.0, read_only=True)
    validation_torque: float = param(0.15, 'multisine amplitude (sum of the components) of the '
                                     'held-out part', 'N m', 0.0, read_only=True)
    validation_time: float = param(12.0, 'held-out multisine part', 's', 0.0, read_only=True)
    stop_time: float = param(3.0, 'hold at the end', 's', 0.0, read_only=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise IdentParameterError(f'experiment {f.name} must be a finite number >= 0, '
                                          f'got {v!r}')
        for name in ('torque_limit', 'arm_limit', 'hold_kp', 'chirp_f0', 'chirp_f1',
                     'free_swing_time', 'excitation_time', 'validation_time', 'stop_time'):
            if getattr(self, name) <= 0.0:
                raise IdentParameterError(f'experiment {name} must be > 0, '
                                          f'got {getattr(self, name)!r}')
        if self.chirp_f1 <= self.chirp_f0:
            raise IdentParameterError(f'chirp_f1 ({self.chirp_f1:g} Hz) must exceed chirp_f0 '
                                      f'({self.chirp_f0:g} Hz)')
        if self.excitation_torque + self.centre_kp * self.arm_limit > 10.0 * self.torque_limit:
            raise IdentParameterError('excitation_torque and centre_kp are far beyond '
                                      'torque_limit')

    @property
    def nominal_duration(self) -> float:
        """Length of the experiment when pumping and damping take their longest [s]."""
        return (self.settle_time + self.pump_time + self.free_swing_time + self.damp_time
                + self.excitation_time + self.validation_time + self.stop_time)


def wrap_hanging(q2: float) -> float:
    """Pendulum angle from hanging, in (-pi, pi] [rad]."""
    return math.remainder(q2 - math.pi, TWO_PI)


# Multisine of the validation phase: (relative amplitude, frequency Hz, phase rad).
_MULTISINE = ((0.45, 0.37, 0.0), (0.35, 0.83, 1.3), (0.20, 1.9, 2.1))


class IdentExperiment:
    """See the module docstring. Feed every sample in time order; t in seconds."""

    def __init__(self, config: ExperimentConfig | None = None) -> None:
        self.config = config or ExperimentConfig()
        self.phase = PHASES[0]
        self.events: list[tuple[str, float]] = []
        self.aborted = ''
        self._home: float | None = None
        self._phase_start = 0.0
        self._peak = 0.0           # largest |q2 - hanging| in the current half swing
        self._last_peak = 0.0      # amplitude of the last completed half swing
        self._last_dq2 = 0.0

    @property
    def done(self) -> bool:
        return self.phase == 'done'

    def _enter(self, phase: str, t: float) -> None:
        self.phase = phase
        self._phase_start = t
        self.events.append((phase, t))

    def _amplitude(self, q2: float, dq2: float) -> float:
        """
        Swing amplitude from hanging.

        The peak of the last half swing (velocity sign changes at the turning points), or the
        current excursion if larger.
        """
        x = abs(wrap_hanging(q2))
        self._peak = max(self._peak, x)
        if dq2 * self._last_dq2 < 0.0:
            self._last_peak, self._peak = self._peak, x
        self._last_dq2 = dq2
        return max(self._last_peak, x)

    def _pd(self, setpoint: float, q1: float, dq1: float) -> float:
        c = self.config
        return c.hold_kp * (setpoint - q1) - c.hold_kd * dq1

    def step(self, t: float, state) -> float:
        """
        Return the arm torque [N m] to apply from sample time t [s] until the next sample.

        For the measured state (q1, q2, dq1, dq2) [rad, rad/s].
        """
        c = self.config
        q1, q2, dq1, dq2 = (float(v) for v in state)
        if not all(math.isfinite(v) for v in (t, q1, q2, dq1, dq2)):
            if self.phase != 'done':
                self.aborted = 'non-finite measurement'
                self._enter('done', t if math.isfinite(t) else self._phase_start)
            return 0.0
        if self._home is None:
            self._home = q1
            self._enter(PHASES[0], t)
        amplitude = self._amplitude(q2, dq2)
        if self.phase not in ('stop', 'done') and abs(q1 - self._home) > c.arm_limit:
            self.aborted = (f'arm {q1 - self._home:+.3f} rad from its start, beyond arm_limit '
                            f'{c.arm_limit:g} rad, in phase {self.phase}')
            self._enter('stop', t)
        self._advance(t, amplitude)
        return max(-c.torque_limit, min(c.torque_limit, self._torque(t, q1, q2, dq1, dq2)))

    def _advance(self, t: float, amplitude: float) -> None:
        c = self.config
        elapsed = t - self._phase_start
        nxt = None
        if self.phase == 'settle' and elapsed >= c.settle_time:
            nxt = 'pump'
        elif self.phase == 'pump' and (amplitude >= c.swing_amplitude or elapsed >= c.pump_time):
            nxt = 'free_swing'
        elif self.phase == 'free_swing' and elapsed >= c.free_swing_time:
            nxt = 'arm_excitation'
        elif self.phase == 'arm_excitation' and elapsed >= c.excitation_time:
            nxt = 'damp'
        elif self.phase == 'damp' and (elapsed >= c.damp_time
                                       or (elapsed >= 1.0 and amplitude < c.damp_amplitude)):
            nxt = 'validation'
        elif self.phase == 'validation' and elapsed >= c.validation_time:
            nxt = 'stop'
        elif self.phase == 'stop' and elapsed >= c.stop_time:
            nxt = 'done'
        if nxt is not None:
            self._enter(nxt, t)

    def _torque(self, t: float, q1: float, q2: float, dq1: float, dq2: float) -> float:
        c = self.config
        home = self._home
        elapsed = t - self._phase_start
        if self.phase == 'settle':
            return 0.0
        if self.phase in ('free_swing', 'stop'):
            return self._pd(home, q1, dq1)
        if self.phase in ('pump', 'damp'):
            sign = 1.0 if self.phase == 'pump' else -1.0
            drive = max(-c.pump_torque, min(c.pump_torque,
                                            -sign * c.pump_gain * math.cos(q2) * dq2))
            return drive - c.pump_centre_kp * (q1 - home) - c.pump_centre_kd * dq1
        centring = -c.centre_kp * (q1 - home) - c.centre_kd * dq1
        if self.phase == 'arm_excitation':
            # keep the pendulum swinging about swing_amplitude: the P2 terms need sin q2 far
            # from 0 while the arm moves
            regulate = 1.0 if self._last_peak < c.swing_amplitude else -1.0
            keep = max(-c.pump_torque, min(c.pump_torque,
                                           -regulate * c.pump_gain * math.cos(q2) * dq2))
            return c.excitation_torque * math.sin(self._chirp_phase(elapsed)) + centring + keep
        if self.phase == 'validation':
            ramp = min(1.0, elapsed / 0.5)
            return ramp * c.validation_torque * sum(
                a * math.sin(TWO_PI * f * elapsed + ph) for a, f, ph in _MULTISINE) + centring
        return 0.0

    def _chirp_phase(self, elapsed: float) -> float:
        """Phase [rad] of the exponential sweep f(t) = f0 (f1/f0)^(t/T)."""
        c = self.config
        k = math.log(c.chirp_f1 / c.chirp_f0) / c.excitation_time
        return TWO_PI * c.chirp_f0 * (math.exp(k * elapsed) - 1.0) / k
