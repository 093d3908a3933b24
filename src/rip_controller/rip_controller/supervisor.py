"""Mode supervisor and the complete controller: swing-up, catch, balance/tracking, safety.

Modes and transitions (every transition carries a reason):

    IDLE --start / autostart--> SWING_UP   (or straight to BALANCE when already upright)
    SWING_UP --catch test--> BALANCE                         (weights reset to W0)
    BALANCE --|q2| > fall_angle--> SWING_UP                  ("fell"; SAFE after max_falls)
    any --non-finite state or torque, |q1| > arm_limit, fault()--> SAFE
    SAFE --reset--> IDLE

The sampled loop (control_rate, delay_samples): each step first predicts the state at the
time its command acts (rip_controller.predictor); every test and every law sees that
state. dt of the adaptation is bounded to DT_MAX_PERIODS periods, so a late sample or a
stall of this process (a gap in its own clock) cannot make an Euler step of the weights
that kicks the torque to its limit; after a stall the predictor forgets the commands the
plant's watchdog has meanwhile replaced by zero.

The plant model of the swing-up and the catch test: with online_model, the estimate of
rip_controller.online_model, learnt from every step's angles and torque (reset with the
controller); the nominal model otherwise. The balance laws keep the nominal model (the
adaptive law is the paper's answer to its error).

Catch test on the whole state: |q2| < catch_angle, |q2'| < catch_velocity, and a rollout
of the saturated, sampled LQR (designed on the nominal model, rip_controller.lqr) on the
plant model over catch_horizon
from the predicted state ends below catch_level without falling on the way (LQR costs
are rip_controller.lqr's `value`, the arm position left out). With
lqr_catch the LQR
designed for the sampled loop holds the pendulum first; once the LQR cost is below handover_level the torque blends linearly into the balance
law over handover_time. The adaptive law adapts only once the blend is complete and only
in periods where its torque is the torque applied: not saturated, and not clipped or
replaced downstream (the applied torque the plant or driver reports for the last period,
`applied_torque`, matches none of the last delay_samples + 1 commands to within
APPLIED_TOLERANCE u_max).

SAFE: torque 0, except after a fault of the controller's own making (arm limit, falls)
where the arm is still measured: then u = -brake_gain q1' (within swing_u_max) brakes the
arm until |q1'| has stayed below BRAKE_RELEASE_SPEED for BRAKE_RELEASE_HOLD, and only then
is the torque released (a swinging pendulum makes the arm's speed pass through zero while
the arm still carries momentum; braking on damps the swing too). A stale state, a
non-finite state and an external fault (the driver's) give 0 at once.

Hand-back: once the blend is complete, a state whose LQR cost rises above handback_level
(it has left the region the catch test vouched for) is handed back to the LQR, which keeps
the pendulum until the next catch (a BALANCE -> BALANCE transition with the reason). A
law that lost the pendulum once on this plant would lose it again: handing over again and
again only shakes the arm towards its limit.

q2 is wrapped to (-pi, pi] for all angle tests. Torque in IDLE is exactly 0.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from enum import Enum

from rip_controller.gains import ControllerParams
from rip_controller.laws import LawOutput, LqrLaw, lqr_error, make_law
from rip_controller.online_model import OnlineModel
from rip_controller.predictor import StatePredictor
from rip_controller.swingup import SwingUp
from rip_controller.tracking import wrap_angle
from rip_msgs.names import MODES

DT_MAX_PERIODS = 2.0          # dt of one step is at most this many control periods
STALL_PERIODS = 5.0           # a gap of more than this many periods is a stall
APPLIED_TOLERANCE = 0.05      # fraction of u_max: reported vs commanded torque
BRAKE_RELEASE_SPEED = 0.05    # rad/s: SAFE releases the brake below this arm speed ...
BRAKE_RELEASE_HOLD = 0.5      # s: ... held this long
UNIFORM_TOLERANCE = 0.25      # of a period: a dt further off breaks the estimator's stencil


class Mode(str, Enum):
    """The modes of rip_msgs.names.MODES, in that order."""
    IDLE = 'IDLE'
    SWING_UP = 'SWING_UP'
    BALANCE = 'BALANCE'
    SAFE = 'SAFE'

    @property
    def index(self) -> int:
        return MODES.index(self.value)


@dataclass(frozen=True)
class Transition:
    time: float      # s
    source: Mode
    target: Mode
    reason: str


@dataclass
class ControlOutput:
    torque: float                  # N m
    mode: Mode
    law: LawOutput | None          # balance diagnostics, None outside BALANCE
    weight_norms: tuple[float, float]
    transitions: list[Transition]


def _structure(p: ControllerParams):
    return (p.law, p.hidden_neurons, p.nn_seed, p.weight_init, p.model)


def _online_model(p: ControllerParams) -> OnlineModel:
    return OnlineModel(p.model, p.period, p.delay_samples, p.online_model_prior)


def _estimator_key(p: ControllerParams):
    return (p.model, p.control_rate, p.delay_samples, p.online_model_prior)


class Controller:
    """Supervisor + swing-up + catch + balance law. Call `step` once per control period."""

    def __init__(self, params: ControllerParams | None = None, autostart: bool = True) -> None:
        self.params = params or ControllerParams()
        self.autostart = autostart
        self.mode = Mode.IDLE
        self.transitions: list[Transition] = []
        self.law = make_law(self.params)
        self.catch_law = LqrLaw(self.params)
        self.swing_up = SwingUp(self.params)
        self.predictor = StatePredictor(self.params.delay_samples)
        self.online_model = _online_model(self.params)
        self.falls = 0
        self._sent: deque[float] = deque(maxlen=self.params.delay_samples + 1)
        self._braking = False
        self._slow_since: float | None = None
        # the balance stage: None the LQR catch stage, -inf no LQR stage, a time [s] the
        # hand-over blend started at, +inf handed back to the LQR
        self._handover_start: float | None = None
        self._actuator_ok = True

    def set_params(self, params: ControllerParams) -> None:
        """New parameters take effect at the next step; a new network structure or law
        re-initialises the weights."""
        rebuild = _structure(params) != _structure(self.params)
        if _estimator_key(params) != _estimator_key(self.params):
            self.online_model = _online_model(params)
        if params.delay_samples != self.params.delay_samples:
            self.predictor = StatePredictor(params.delay_samples)
            self._sent = deque(maxlen=params.delay_samples + 1)
        self.params = params
        if rebuild:
            self.law = make_law(params)

    def _go(self, t: float, target: Mode, reason: str, out: list[Transition]) -> None:
        if target is not self.mode:
            self._record(Transition(t, self.mode, target, reason), out)
            self.mode = target

    def _record(self, tr: Transition, out: list[Transition]) -> None:
        self.transitions.append(tr)
        out.append(tr)

    def start(self, t: float) -> list[Transition]:
        out: list[Transition] = []
        if self.mode is Mode.IDLE:
            self._go(t, Mode.SWING_UP, 'started', out)
        return out

    def fault(self, t: float, reason: str, brake: bool = False) -> list[Transition]:
        """Go SAFE for a reason seen outside the state (a stale input, a driver fault):
        zero torque, or with `brake` the arm brake first."""
        out: list[Transition] = []
        if self.mode is not Mode.SAFE:
            self._braking = brake
        self._go(t, Mode.SAFE, reason, out)
        return out

    def reset(self, t: float, reason: str = 'reset requested') -> list[Transition]:
        """Re-arm: back to IDLE with the weights at W0, the fall count at 0 (leaves SAFE)."""
        out: list[Transition] = []
        self.law.reset(self.params)
        self.swing_up.reset(self.params)
        self.predictor.reset()
        self.online_model.reset()
        self.falls = 0
        self._braking = False
        self._slow_since = None
        self._go(t, Mode.IDLE, reason, out)
        return out

    @property
    def plant_model(self):
        """The model of the swing-up and the catch test (see the module docstring)."""
        return self.online_model.estimate if self.params.online_model else self.params.model

    def _safety(self, t: float, measured, out: list[Transition]) -> None:
        p = self.params
        if self.mode is Mode.SAFE:
            return
        if not all(math.isfinite(v) for v in measured):
            self._braking = False
            self._go(t, Mode.SAFE, f'non-finite state {tuple(measured)}', out)
        elif abs(measured[0]) > p.arm_limit:
            self._braking = True
            self._go(t, Mode.SAFE, f'arm angle {measured[0]:.3f} rad beyond arm_limit '
                                   f'{p.arm_limit:.3f} rad', out)

    def _check_actuator(self, applied_torque: float | None) -> None:
        """Compare the torque reported for the last period with the commands sent lately
        (which of the last delay_samples + 1 it is depends on where the delay sits)."""
        if applied_torque is None or not math.isfinite(applied_torque) or not self._sent:
            return
        tolerance = APPLIED_TOLERANCE * self.params.u_max
        self._actuator_ok = any(abs(applied_torque - sent) <= tolerance for sent in self._sent)

    def _supervise(self, t: float, state, reference, out: list[Transition]) -> None:
        p = self.params
        q2 = wrap_angle(state[1])
        if self.mode is Mode.SWING_UP and abs(q2) < p.catch_angle and abs(state[3]) < p.catch_velocity:
            cost = self.catch_law.design.rollout(
                self.plant_model, lqr_error(p, state, reference),
                arm_error_max=p.lqr_arm_error_max,
                u_max=p.catch_torque_fraction * p.u_max, horizon=p.catch_horizon,
                fall_angle=p.fall_angle)
            if cost < p.catch_level:
                self.law.reset(p)
                self._handover_start = None if (p.lqr_catch and p.law != 'lqr') else -math.inf
                model = ''
                if p.online_model:
                    model = ', plant model P/P0 ' + ' '.join(
                        f'{f:.2f}' for f in self.online_model.factors())
                self._go(t, Mode.BALANCE, f'caught: |q2|={abs(q2):.3f} rad, |dq2|='
                                          f'{abs(state[3]):.2f} rad/s, LQR rollout ends at cost '
                                          f'{cost:.3g} < catch_level {p.catch_level:g}{model}',
                         out)
        elif self.mode is Mode.BALANCE and abs(q2) > p.fall_angle:
            self.falls += 1
            reason = f'fell: |q2|={abs(q2):.3f} > fall_angle {p.fall_angle} rad'
            if p.max_falls and self.falls >= p.max_falls:
                self._braking = True
                self._go(t, Mode.SAFE, f'{reason}, fall {self.falls} of max_falls '
                                       f'{p.max_falls}', out)
            else:
                self.swing_up.reset(p)
                self._go(t, Mode.SWING_UP, f'{reason} (fall {self.falls})', out)

    def _balance(self, t: float, state, reference, dt: float,
                 out: list[Transition]) -> LawOutput:
        p = self.params
        if self._handover_start == math.inf:     # handed back: the LQR until the next catch
            return self.catch_law.step(p, state, reference, dt)
        if self._handover_start is None:
            catch = self.catch_law.step(p, state, reference, dt)
            err = lqr_error(p, state, reference)
            if self.catch_law.design.value(err) < p.handover_level:
                self._handover_start = t
            else:
                return catch
        blend = 1.0 if p.handover_time <= 0.0 else (t - self._handover_start) / p.handover_time
        if blend >= 1.0:
            if p.lqr_catch and p.law != 'lqr' and p.handback_level > 0.0:
                cost = self.catch_law.design.value(lqr_error(p, state, reference))
                if cost > p.handback_level:
                    self._handover_start = math.inf
                    self._record(Transition(t, Mode.BALANCE, Mode.BALANCE,
                                            f'handed back to the LQR: cost {cost:.3g} > '
                                            f'handback_level {p.handback_level:g} under law '
                                            f'{p.law}'), out)
                    return self.catch_law.step(p, state, reference, dt)
            return self.law.step(p, state, reference, dt, self._actuator_ok)
        catch = self.catch_law.step(p, state, reference, dt)
        law = self.law.step(p, state, reference, dt, False)
        u = (1.0 - blend) * catch.torque + blend * law.torque
        return LawOutput(u, law.y, law.e1, law.e2, law.F_hat, law.G_hat, u)

    def step(self, t: float, measured, reference, dt: float,
             applied_torque: float | None = None) -> ControlOutput:
        """Torque [N m] for the measured state (q1, q2, dq1, dq2) and the reference
        (q_d, q_d', q_d''); `applied_torque` is the torque the plant or driver reports as
        applied over the last period (None when unknown)."""
        p = self.params
        out: list[Transition] = []
        period = p.period
        if dt > STALL_PERIODS * period:
            self.predictor.reset()
            self._sent.clear()
        if abs(dt - period) > UNIFORM_TOLERANCE * period:
            self.online_model.gap()
        dt = min(max(dt, 0.0), DT_MAX_PERIODS * period)
        self._check_actuator(applied_torque)
        self.online_model.observe(measured[0], measured[1])
        self._safety(t, measured, out)
        state = (self.predictor.predict(p.model, measured, period)
                 if self.mode is not Mode.SAFE else tuple(measured))
        if self.mode is Mode.IDLE and self.autostart:
            self._go(t, Mode.SWING_UP, 'autostart', out)
        if self.mode in (Mode.SWING_UP, Mode.BALANCE):
            self._supervise(t, state, reference, out)

        law_out = None
        torque = 0.0
        if self.mode is Mode.SWING_UP:
            torque = self.swing_up.torque(p, state, self.plant_model)
        elif self.mode is Mode.BALANCE:
            law_out = self._balance(t, state, reference, dt, out)
            torque = law_out.torque
        elif self.mode is Mode.SAFE and self._braking:
            if abs(measured[2]) > BRAKE_RELEASE_SPEED:
                self._slow_since = None
            elif self._slow_since is None:
                self._slow_since = t
            if self._slow_since is not None and t - self._slow_since >= BRAKE_RELEASE_HOLD:
                self._braking = False
                self._slow_since = None
            else:
                torque = max(-p.swing_u_max, min(p.swing_u_max, -p.brake_gain * measured[2]))
        if not math.isfinite(torque):
            self._braking = False
            self._go(t, Mode.SAFE, f'non-finite torque {torque!r} in {self.mode.value}', out)
            torque = 0.0
        self.predictor.record(torque)
        self._sent.append(torque)
        self.online_model.record(torque, self._actuator_ok)
        return ControlOutput(torque, self.mode, law_out, self.law.weight_norms, out)
