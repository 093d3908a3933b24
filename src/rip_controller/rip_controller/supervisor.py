# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Mode supervisor and the complete controller: swing-up, catch, balance/tracking, safety.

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
controller); the nominal model otherwise. The exact law, the LQR and the predictor keep
the nominal model (the adaptive law is the paper's answer to its error). With weight_init
`online` the adaptive law's initial weights W0 are fitted at every catch to the plant model
or the nominal model, whichever has the larger |G| at upright (`_refit_weights`): the
networks start from the plant's own G where the nominal model understates it (a strongly
coupled plant, P1 P4 close to P3^2, has a |G| several times the nominal one, and the law's
loop gain, which scales with G / G_hat, would be as many times too high), and from the
nominal model where the estimate would make the loop gain larger.

Catch test on the whole state: |q2| < catch_angle, |q2'| < catch_velocity, and a rollout
of the saturated, sampled LQR (designed on the nominal model, rip_controller.lqr) on the
plant model over catch_horizon from the predicted state ends below catch_level without
falling on the way, and with the arm able to stop within catch_arm_reach arm_limit under
the brake at every step of it (the arm-limit rule below, with a margin for model error).
LQR costs are rip_controller.lqr's `value`, the arm position left out.
With lqr_catch the LQR designed for the sampled loop holds the pendulum first; once the LQR
cost is below handover_level the torque blends linearly into the balance law over
handover_time. The adaptive law adapts only once the blend is complete and only
in periods where its torque is the torque applied: not saturated, and not clipped or
replaced downstream (the applied torque the plant or driver reports for the last period,
`applied_torque`, matches none of the last delay_samples + 1 commands to within
APPLIED_TOLERANCE u_max).

The torque losses of the rig: the swing-up's and the balance law's torques go out through
rip_controller.compensation (the dead-zone's inverse and the arm friction's feed-forward:
the identified values where set, and in BALANCE otherwise the online model's estimate of
the arm's friction, with arm_friction_learning and online_model). The pendulum angle
measured is corrected for the encoder's zero offset first (rip_controller.zero_offset),
estimated online while the pendulum balances.

Arm limit: SAFE when |q1| > arm_limit, and in BALANCE already when the arm moving as it is
would stop beyond arm_limit under the full brake (q1 + q1' |q1'| / (2 g1 swing_u_max), g1 of
the plant model at the measured q2): a balance law that lets the arm run away is stopped
while there is room to brake inside the driver's soft limit. In SWING_UP the arm's fast
swings are the pumping's own and only the angle counts.

SAFE: torque 0, except after a fault of the controller's own making (arm limit, falls)
where the arm is still measured: then u = -brake_gain q1' (within swing_u_max) brakes the
arm until |q1'| has stayed below BRAKE_RELEASE_SPEED for BRAKE_RELEASE_HOLD, and only then
is the torque released (a swinging pendulum makes the arm's speed pass through zero while
the arm still carries momentum; braking on damps the swing too). A stale state, a
non-finite state and an external fault (the driver's) give 0 at once.

Hand-back: once the blend is complete, a state whose LQR cost rises above handback_level
(it has left the region the catch test vouched for) is handed back to the LQR (a BALANCE ->
BALANCE transition with the reason), which hands over again once its cost is below
handover_level, max_handbacks times; at the hand-back after those, the LQR keeps the
pendulum: a law that keeps losing the pendulum on this plant would lose it again, and
handing over again and again only shakes the arm towards its limit. Most hand-backs come
from a transient (the arm far from its reference just after a catch, a push), which the
law, handed over again from a settled state, does not repeat. A hand-back counts for
handback_memory [s] (0: until the next catch): once that has passed since the last one,
the count starts afresh and an LQR that kept the pendulum hands over again once settled,
so that a rig pushed now and then does not end on the LQR for good.

q2 is wrapped to (-pi, pi] for all angle tests. Torque in IDLE is exactly 0.

Implementation: one step is `controller_step`, compiled (rip_core.jit) and working on the
state arrays of the parts (the law's weights, the swing-up's energy scale, the online
model, the predictor's commands) and of the supervisor itself (`state`, indices below).
`Controller` holds those arrays, turns the step's events into Transitions with their
reasons, and handles what comes from outside (start, fault, reset, new parameters). The
headless loop (rip_controller.closed_loop) runs the same step inside its own compiled loop.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass
from enum import Enum

import numpy as np

from rip_controller.compensation import compensated_torque, motor_torque
from rip_controller.gains import ControllerParams
from rip_controller.laws import (NO_FIT, AdaptiveNeuralLaw, LawOutput, LqrLaw, adaptive_law,
                                 exact_law, lqr_error_kernel, lqr_law, make_law,
                                 reset_weights, weight_norm_pair)
from rip_controller.lqr import arm_stop, cost_to_go, rollout_cost
from rip_controller.neural import fit_output_weights
from rip_controller.online_model import (FRICTION, OnlineModel, model_gap, model_observe,
                                         model_record)
from rip_controller.predictor import StatePredictor, predict_state, record_command
from rip_controller.swingup import SwingUp, reset_swing_up, swing_up_torque
from rip_controller.tracking import wrap_angle
from rip_controller.zero_offset import (ESTIMATE, zero_offset_pause, zero_offset_reset,
                                        zero_offset_state, zero_offset_update)
from rip_core.jit import njit
from rip_model.dynamics import affine_kernel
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


MODE_LIST = tuple(Mode)
IDLE, SWING_UP, BALANCE, SAFE = (m.index for m in MODE_LIST)
LAW_CODES = {'adaptive': 0, 'exact': 1, 'lqr': 2}
ADAPTIVE, EXACT, LQR = 0, 1, 2

# The supervisor's state array: mode index, falls, braking (0/1), the time the arm became
# slow while braking (NaN: not slow), the balance stage (NaN the LQR catch stage, -inf no
# LQR stage, a time [s] the hand-over blend started at, +inf handed back to the LQR),
# whether the last torque was applied (0/1), how many commands `sent` holds, autostart
# (0/1), the hand-backs counted (since the catch, or since the last was forgotten), the time
# [s] of the last hand-back, and how many events the step left in the event array.
(MODE, FALLS, BRAKING, SLOW_SINCE, STAGE, ACTUATOR_OK, SENT_COUNT, AUTOSTART,
 HANDBACKS, HANDBACK_TIME, EVENTS) = range(11)

# Events of a step, one row each: time, source mode, target mode, code, then the numbers
# its reason needs (see `_reason`).
(EVENT_NON_FINITE_STATE, EVENT_ARM_LIMIT, EVENT_AUTOSTART, EVENT_CAUGHT, EVENT_FELL,
 EVENT_FELL_SAFE, EVENT_HANDED_BACK, EVENT_NON_FINITE_TORQUE, EVENT_ARM_STOP) = range(1, 10)
EVENT_COLUMNS = 16
STEP_EVENT_ROWS = 8          # more than one step can raise (autostart + catch + ...)

# The numbers of ControllerParams the step reads (plus what is derived from them).
StepGains = namedtuple('StepGains', (
    'k1', 'k2', 'k3', 'K_f', 'K_g', 'k_wf', 'k_wg', 'G_min', 'eta', 'robust_width',
    'hidden_neurons', 'law', 'u_max', 'period', 'lqr_catch', 'lqr_arm_error_max',
    'catch_steps', 'catch_level', 'catch_torque_fraction', 'catch_arm_reach',
    'handover_level', 'handover_time', 'handback_level', 'max_handbacks', 'handback_memory',
    'swing_gain',
    'swing_energy_margin', 'swing_arm_kp',
    'swing_arm_kd', 'swing_u_max', 'swing_apex_gain', 'catch_angle', 'catch_velocity',
    'fall_angle', 'max_falls', 'arm_limit', 'brake_gain', 'online_model', 'lqr_period',
    'arm_feedforward', 'om_span', 'om_stride', 'pendulum_offset_time',
    'pendulum_offset_limit', 'arm_friction_compensation', 'deadzone_compensation',
    'friction_velocity', 'refit_weights', 'model_friction_velocity'))


def step_gains(p: ControllerParams, catch_law: LqrLaw, online: OnlineModel) -> StepGains:
    design = catch_law.design
    return StepGains(
        p.k1, p.k2, p.k3, p.K_f, p.K_g, p.k_wf, p.k_wg, p.G_min, p.eta, p.robust_width,
        p.hidden_neurons, LAW_CODES[p.law], p.u_max, p.period, p.lqr_catch,
        p.lqr_arm_error_max, max(1, round(p.catch_horizon / design.period)), p.catch_level,
        p.catch_torque_fraction, p.catch_arm_reach, p.handover_level, p.handover_time,
        p.handback_level, p.max_handbacks, p.handback_memory,
        p.swing_gain, p.swing_energy_margin, p.swing_arm_kp, p.swing_arm_kd, p.swing_u_max,
        p.swing_apex_gain, p.catch_angle, p.catch_velocity, p.fall_angle, p.max_falls,
        p.arm_limit, p.brake_gain, p.online_model, design.period,
        float(design.arm_feedforward), online.span, online.stride, p.pendulum_offset_time,
        p.pendulum_offset_limit, p.arm_friction_compensation, p.deadzone_compensation,
        p.friction_velocity, p.weight_init == 'online', _model_friction_velocity(p))


@dataclass(frozen=True)
class Transition:
    time: float      # s
    source: Mode
    target: Mode
    reason: str
    fell: bool = False   # the pendulum passed fall_angle in BALANCE (to SWING_UP, or SAFE)


@dataclass
class ControlOutput:
    torque: float                  # N m
    mode: Mode
    law: LawOutput | None          # balance diagnostics, None outside BALANCE
    weight_norms: tuple[float, float]
    transitions: list[Transition]


def _structure(p: ControllerParams):
    return (p.law, p.hidden_neurons, p.nn_seed, p.weight_init, p.model)


def _model_friction_velocity(p: ControllerParams) -> float:
    """v_s of the online model's friction column [rad/s]; 0 where the friction is not learnt."""
    return p.friction_velocity if p.arm_friction_learning and p.online_model else 0.0


def _online_model(p: ControllerParams) -> OnlineModel:
    return OnlineModel(p.model, p.period, p.delay_samples, p.online_model_prior,
                       _model_friction_velocity(p))


def _estimator_key(p: ControllerParams):
    return (p.model, p.control_rate, p.delay_samples, p.online_model_prior)


def _no_weights() -> tuple:
    """
    Return (x, V, W, W0, phi, fit states, fit map) of no network, for the exact and LQR laws.

    Empty arrays of the adaptive law's types, so that one compiled step serves every law.
    """
    return np.ones(4), np.zeros((4, 0)), np.zeros(0), np.zeros(0), np.zeros(0), *NO_FIT


class Controller:
    """Supervisor + swing-up + catch + balance law. Call `step` once per control period."""

    def __init__(self, params: ControllerParams | None = None, autostart: bool = True) -> None:
        self.params = params or ControllerParams()
        self.transitions: list[Transition] = []
        self.state = np.zeros(EVENTS + 1)
        self.state[MODE] = IDLE
        self.state[SLOW_SINCE] = math.nan
        self.state[STAGE] = math.nan
        self.state[ACTUATOR_OK] = 1.0
        self.autostart = autostart
        self.events = np.zeros((STEP_EVENT_ROWS, EVENT_COLUMNS))
        self.law = make_law(self.params)
        self.catch_law = LqrLaw(self.params)
        self.swing_up = SwingUp(self.params)
        self.predictor = StatePredictor(self.params.delay_samples)
        self.online_model = _online_model(self.params)
        self.sent = np.zeros(self.params.delay_samples + 1)
        self.zero_offset = zero_offset_state(self.params.pendulum_offset)
        self._rebuilt()

    # -- the state kept in `state`, by name ----------------------------------------------
    @property
    def mode(self) -> Mode:
        return MODE_LIST[int(self.state[MODE])]

    @property
    def falls(self) -> int:
        return int(self.state[FALLS])

    @property
    def autostart(self) -> bool:
        return bool(self.state[AUTOSTART])

    @autostart.setter
    def autostart(self, value: bool) -> None:
        self.state[AUTOSTART] = float(bool(value))

    @property
    def pendulum_zero_offset(self) -> float:
        """Return the pendulum encoder's zero offset the controller corrects for [rad]."""
        return float(self.zero_offset[ESTIMATE])

    @property
    def plant_model(self):
        """Return the model of the swing-up and the catch test (see the module docstring)."""
        return self.online_model.estimate if self.params.online_model else self.params.model

    def _rebuilt(self) -> None:
        """Refresh what the step takes from the parts after one of them was replaced."""
        self.catch_law.reset(self.params)
        self.gains = step_gains(self.params, self.catch_law, self.online_model)
        self.model = np.array(self.params.model.as_tuple())
        self.weights = ((*self.law.arrays, *self.law.fit_arrays)
                        if isinstance(self.law, AdaptiveNeuralLaw) else _no_weights())

    def arrays(self, events: np.ndarray | None = None) -> tuple:
        """
        Return everything `controller_step` works on, in its order.

        `events`: another event array than the step's own.
        """
        return (self.gains, self.state, self.events if events is None else events,
                self.sent, self.predictor.commands,
                self.swing_up.state, self.online_model.arrays, self.weights,
                self.catch_law.design.gain, self.catch_law.design.cost, self.model,
                self.zero_offset)

    def set_params(self, params: ControllerParams) -> None:
        """
        Set new parameters; they take effect at the next step.

        A new network structure or law re-initialises the weights.
        """
        rebuild = _structure(params) != _structure(self.params)
        if params.pendulum_offset != self.params.pendulum_offset:
            zero_offset_reset(self.zero_offset, params.pendulum_offset)
        limit = params.pendulum_offset_limit   # a lower limit holds at once
        self.zero_offset[ESTIMATE] = max(-limit, min(limit, self.zero_offset[ESTIMATE]))
        if _estimator_key(params) != _estimator_key(self.params):
            self.online_model = _online_model(params)
        self.online_model.friction_velocity = _model_friction_velocity(params)
        if params.delay_samples != self.params.delay_samples:
            self.predictor = StatePredictor(params.delay_samples)
            self.sent = np.zeros(params.delay_samples + 1)
            self.state[SENT_COUNT] = 0.0
        self.params = params
        if rebuild:
            self.law = make_law(params)
        self._rebuilt()

    def _go(self, t: float, target: Mode, reason: str, out: list[Transition]) -> None:
        if target is not self.mode:
            tr = Transition(t, self.mode, target, reason)
            self.transitions.append(tr)
            out.append(tr)
            self.state[MODE] = target.index

    def start(self, t: float) -> list[Transition]:
        out: list[Transition] = []
        if self.mode is Mode.IDLE:
            self._go(t, Mode.SWING_UP, 'started', out)
        return out

    def fault(self, t: float, reason: str, brake: bool = False) -> list[Transition]:
        """
        Go SAFE for a reason seen outside the state (a stale input, a driver fault).

        Zero torque, or with `brake` the arm brake first.
        """
        out: list[Transition] = []
        if self.mode is not Mode.SAFE:
            self.state[BRAKING] = float(brake)
        self._go(t, Mode.SAFE, reason, out)
        return out

    def reset(self, t: float, reason: str = 'reset requested') -> list[Transition]:
        """Re-arm: back to IDLE with the weights at W0, the fall count at 0 (leaves SAFE)."""
        out: list[Transition] = []
        self.law.reset(self.params)
        self.swing_up.reset(self.params)
        self.predictor.reset()
        self.online_model.reset()
        zero_offset_reset(self.zero_offset, self.params.pendulum_offset)
        self.state[FALLS] = 0.0
        self.state[BRAKING] = 0.0
        self.state[SLOW_SINCE] = math.nan
        self._go(t, Mode.IDLE, reason, out)
        return out

    def step(self, t: float, measured, reference, dt: float,
             applied_torque: float | None = None) -> ControlOutput:
        """
        Compute the torque [N m] for the measured state and the reference.

        The measured state is (q1, q2, dq1, dq2), the reference (q_d, q_d', q_d'');
        `applied_torque` is the torque the plant or driver reports as applied over the last
        period (None when unknown).
        """
        self.state[EVENTS] = 0.0
        out = controller_step(*self.arrays(), float(t), float(measured[0]),
                              float(measured[1]), float(measured[2]), float(measured[3]),
                              float(reference[0]), float(reference[1]), float(reference[2]),
                              float(dt), math.nan if applied_torque is None
                              else float(applied_torque))
        transitions = self.drain_events()
        torque, mode, has_law = out[0], MODE_LIST[out[1]], out[2]
        law = LawOutput(torque, *out[3:9]) if has_law else None
        return ControlOutput(torque, mode, law, (out[9], out[10]), transitions)

    def drain_events(self, events: np.ndarray | None = None) -> list[Transition]:
        """
        Return the Transitions of the events a step (or the headless loop) left in `events`.

        `events` defaults to this controller's own array. The Transitions are appended to
        `transitions`; the array is emptied.
        """
        events = self.events if events is None else events
        count = int(self.state[EVENTS])
        out = [Transition(float(row[0]), MODE_LIST[int(row[1])], MODE_LIST[int(row[2])],
                          self._reason(row), int(row[3]) in (EVENT_FELL, EVENT_FELL_SAFE))
               for row in events[:count]]
        self.state[EVENTS] = 0.0
        self.transitions.extend(out)
        return out

    def _reason(self, row: np.ndarray) -> str:
        p = self.params
        code, v = int(row[3]), row[4:]
        if code == EVENT_NON_FINITE_STATE:
            return f'non-finite state {tuple(float(x) for x in v[:4])}'
        if code == EVENT_ARM_LIMIT:
            return f'arm angle {v[0]:.3f} rad beyond arm_limit {p.arm_limit:.3f} rad'
        if code == EVENT_ARM_STOP:
            return (f'arm at {v[0]:.3f} rad moving at {v[1]:.2f} rad/s would stop at '
                    f'{v[2]:.3f} rad under the brake, beyond arm_limit {p.arm_limit:.3f} rad')
        if code == EVENT_AUTOSTART:
            return 'autostart'
        if code == EVENT_CAUGHT:
            model = (', plant model P/P0 ' + ' '.join(f'{f:.2f}' for f in v[3:10])
                     + f', arm friction {v[11]:.3g} N m' if p.online_model else '')
            fit = f', W0 fitted to G {v[10]:.3g}' if math.isfinite(v[10]) else ''
            return (f'caught: |q2|={v[0]:.3f} rad, |dq2|={v[1]:.2f} rad/s, LQR rollout ends '
                    f'at cost {v[2]:.3g} < catch_level {p.catch_level:g}{model}{fit}')
        if code in (EVENT_FELL, EVENT_FELL_SAFE):
            reason = f'fell: |q2|={v[0]:.3f} > fall_angle {p.fall_angle} rad'
            if code == EVENT_FELL_SAFE:
                return f'{reason}, fall {int(v[1])} of max_falls {p.max_falls}'
            return f'{reason} (fall {int(v[1])})'
        if code == EVENT_HANDED_BACK:
            return (f'handed back to the LQR: cost {v[0]:.3g} > handback_level '
                    f'{p.handback_level:g} under law {p.law} (hand-back {int(v[1])} of '
                    f'max_handbacks {p.max_handbacks})')
        return f'non-finite torque {float(v[0])!r} in {MODE_LIST[int(v[1])].value}'


def warm_up(params: ControllerParams) -> None:
    """
    Run one throwaway step.

    So the compiled step is loaded (or compiled, on a fresh install) before the first real
    sample instead of stalling it by seconds.
    """
    Controller(params).step(0.0, (0.0, 0.1, 0.0, 0.0), (0.0, 0.0, 0.0), params.period)


# -- the compiled step ---------------------------------------------------------------------
@njit(inline=True)
def _event(state, events, t, target, code, v0=0.0, v1=0.0, v2=0.0, v3=0.0):
    """
    Record a transition to `target` (even to the same mode: the hand-back).

    Return the row for further numbers.
    """
    row = events[int(state[EVENTS])]
    row[0], row[1], row[2], row[3] = t, state[MODE], target, code
    row[4], row[5], row[6], row[7] = v0, v1, v2, v3
    state[EVENTS] += 1.0
    state[MODE] = target
    return row


@njit(inline=True)
def _go(state, events, t, target, code, v0=0.0, v1=0.0, v2=0.0, v3=0.0):
    if target != state[MODE]:
        _event(state, events, t, target, code, v0, v1, v2, v3)


@njit(inline=True)
def _law(g, state, weights, gain, model, law, q1, q2, dq1, dq2, q_d, dq_d, ddq_d, dt, adapt):
    """One step of the balance law `law`: (u, y, e1, e2, F, G, u_raw)."""
    if law == ADAPTIVE:
        x, v, w, w0, phi, _, _ = weights
        u, y, e1, e2, f, gg, raw, _, _ = adaptive_law(
            x, v, w, w0, phi, g.hidden_neurons, g.k1, g.k2, g.k3, g.K_f, g.K_g, g.k_wf,
            g.k_wg, g.G_min, g.eta, g.robust_width, g.u_max, q1, q2, dq1, dq2, q_d, dq_d,
            ddq_d, dt, adapt)
        return u, y, e1, e2, f, gg, raw
    if law == EXACT:
        return exact_law(model, g.k1, g.k2, g.k3, g.u_max, q1, q2, dq1, dq2, q_d, dq_d, ddq_d)
    return _lqr(g, gain, q1, q2, dq1, dq2, q_d, dq_d, ddq_d)


@njit(inline=True)
def _lqr(g, gain, q1, q2, dq1, dq2, q_d, dq_d, ddq_d):
    return lqr_law(gain, g.arm_feedforward, g.k1, g.k2, g.u_max, g.lqr_arm_error_max, q1, q2,
                   dq1, dq2, q_d, dq_d, ddq_d)


@njit(inline=True)
def _lqr_value(g, cost, q1, q2, dq1, dq2, q_d, dq_d):
    """lqr.value of the LQR error of this state [s], the arm position left out."""
    err = lqr_error_kernel(g.lqr_arm_error_max, q1, q2, dq1, dq2, q_d, dq_d)
    return cost_to_go(cost, g.lqr_period, 0.0, err[1], err[2], err[3])


@njit(inline=True)
def _balance(g, state, events, weights, gain, cost, model, t, q1, q2, dq1, dq2, q_d, dq_d,
             ddq_d, dt):
    """Run the balance stage: the LQR catch, the blend, the law, the hand-back."""
    forgotten = g.handback_memory > 0.0 and t - state[HANDBACK_TIME] > g.handback_memory
    if state[STAGE] == math.inf:     # kept: the LQR until handback_memory or the next catch
        if not forgotten:
            return _lqr(g, gain, q1, q2, dq1, dq2, q_d, dq_d, ddq_d)
        state[HANDBACKS] = 0.0       # ... or until its hand-backs are forgotten
        state[STAGE] = math.nan
    if math.isnan(state[STAGE]):
        catch = _lqr(g, gain, q1, q2, dq1, dq2, q_d, dq_d, ddq_d)
        if _lqr_value(g, cost, q1, q2, dq1, dq2, q_d, dq_d) < g.handover_level:
            state[STAGE] = t
        else:
            return catch
    blend = 1.0 if g.handover_time <= 0.0 else (t - state[STAGE]) / g.handover_time
    if blend >= 1.0:
        if g.lqr_catch and g.law != LQR and g.handback_level > 0.0:
            value = _lqr_value(g, cost, q1, q2, dq1, dq2, q_d, dq_d)
            if value > g.handback_level:
                if forgotten:
                    state[HANDBACKS] = 0.0
                state[HANDBACKS] += 1.0
                state[HANDBACK_TIME] = t
                # the LQR's catch stage hands over again once settled, max_handbacks times,
                # to the law from W0 as at a catch (its weights may have learnt the loss)
                state[STAGE] = math.nan if state[HANDBACKS] <= g.max_handbacks else math.inf
                if g.law == ADAPTIVE:
                    x, v, w, w0, phi, _, _ = weights
                    reset_weights(w, w0, x, phi)
                _event(state, events, t, BALANCE, EVENT_HANDED_BACK, value, state[HANDBACKS])
                return _lqr(g, gain, q1, q2, dq1, dq2, q_d, dq_d, ddq_d)
        return _law(g, state, weights, gain, model, g.law, q1, q2, dq1, dq2, q_d, dq_d,
                    ddq_d, dt, state[ACTUATOR_OK] != 0.0)
    catch = _lqr(g, gain, q1, q2, dq1, dq2, q_d, dq_d, ddq_d)
    law = _law(g, state, weights, gain, model, g.law, q1, q2, dq1, dq2, q_d, dq_d, ddq_d, dt,
               False)
    u = (1.0 - blend) * catch[0] + blend * law[0]
    return u, law[1], law[2], law[3], law[4], law[5], u


@njit(inline=True)
def _brake_accel(m, brake_torque, q2, dq1):
    """Return the arm's deceleration [rad/s^2] under a brake of brake_torque [N m] (g1, eq. 4)."""
    return brake_torque * affine_kernel(m[0], m[1], m[2], m[3], m[4], m[5], m[6], q2, dq1,
                                        0.0)[2]


@njit(inline=True)
def _arm_stop(m, brake_torque, q1, q2, dq1):
    """Where the arm [rad] comes to rest under a full brake, the pendulum's reaction left out."""
    return arm_stop(q1, dq1, _brake_accel(m, brake_torque, q2, dq1))


@njit(inline=True)
def _upright_gain(m):
    """G of eq. (19) at upright and rest [rad/(s^2 N m)] of the model m (P1..P7)."""
    _, _, g1, g2 = affine_kernel(m[0], m[1], m[2], m[3], m[4], m[5], m[6], 0.0, 0.0, 0.0)
    return g1 + g2


@njit(inline=True)
def _refit_weights(w0, fit_states, fit_map, estimate, model):
    """
    Fit W0 to the estimate of the plant or to the nominal model, whichever has the larger |G|.

    Returns the G at upright [rad/(s^2 N m)] of the model W0 was fitted to. The law's loop
    gain scales with G / G_hat: a |G_hat| too small multiplies it (with a sample of delay at
    100 Hz, an oscillation that the hand-back ends), one too large only slows the law until
    the G network has adapted. The estimate is taken where it says the plant's |G| is the
    larger, and only with the sign of Remark 1 (G < 0 at upright).
    """
    g_estimate, g_model = _upright_gain(estimate), _upright_gain(model)
    take = g_estimate < 0.0 and abs(g_estimate) > abs(g_model)
    m = estimate if take else model
    fit_output_weights(w0, fit_states, fit_map, m[0], m[1], m[2], m[3], m[4], m[5], m[6])
    return g_estimate if take else g_model


@njit(inline=True)
def _supervise(g, state, events, swing, online, weights, gain, cost, model, t, q1, q2, dq1,
               dq2, q_d, dq_d):
    """Run the catch test in SWING_UP, the fall test in BALANCE."""
    wrapped = wrap_angle(q2)
    mode = state[MODE]
    p_hat = online[6]
    if mode == SWING_UP and abs(wrapped) < g.catch_angle and abs(dq2) < g.catch_velocity:
        m = p_hat if g.online_model else model
        e = lqr_error_kernel(g.lqr_arm_error_max, q1, q2, dq1, dq2, q_d, dq_d)
        brake_accel = _brake_accel(m, g.swing_u_max, wrapped, dq1)
        value = rollout_cost(m[0], m[1], m[2], m[3], m[4], m[5], m[6], gain, cost,
                             g.lqr_arm_error_max, g.catch_torque_fraction * g.u_max,
                             g.lqr_period, g.catch_steps, g.fall_angle, q_d,
                             g.catch_arm_reach * g.arm_limit, brake_accel, q1 - q_d, e[1],
                             e[2], e[3])
        if value < g.catch_level:
            fit_gain = math.nan
            if g.law == ADAPTIVE:
                x, v, w, w0, phi, fit_states, fit_map = weights
                if g.refit_weights:
                    fit_gain = _refit_weights(w0, fit_states, fit_map, m, model)
                reset_weights(w, w0, x, phi)
            state[STAGE] = math.nan if (g.lqr_catch and g.law != LQR) else -math.inf
            state[HANDBACKS] = 0.0
            row = _event(state, events, t, BALANCE, EVENT_CAUGHT, abs(wrapped), abs(dq2),
                         value)
            p0 = online[7]
            for i in range(7):
                row[7 + i] = p_hat[i] / p0[i]
            row[14] = fit_gain
            row[15] = p_hat[FRICTION]
    elif mode == BALANCE and abs(wrapped) > g.fall_angle:
        state[FALLS] += 1.0
        if g.max_falls and state[FALLS] >= g.max_falls:
            state[BRAKING] = 1.0
            _event(state, events, t, SAFE, EVENT_FELL_SAFE, abs(wrapped), state[FALLS])
        else:
            reset_swing_up(swing)
            _event(state, events, t, SWING_UP, EVENT_FELL, abs(wrapped), state[FALLS])


@njit
def controller_step(g, state, events, sent, commands, swing, online, weights, gain, cost,
                    model, offset, t, m1, m2, m3, m4, q_d, dq_d, ddq_d, dt, applied):
    """
    Controller.step on its arrays (see `Controller.arrays`); `applied` NaN when unknown.

    m2 is the pendulum angle as measured; the step corrects it for the zero offset
    (rip_controller.zero_offset) before anything else sees it.

    Returns (torque, mode index, has law output, y, e1, e2, F_hat, G_hat, u_raw, |W_f|,
    |W_g|).
    """
    counters, angles, om_sent, pending, normal, rhs, p_hat, p0, prior, tri = online
    period = g.period
    if dt > STALL_PERIODS * period:
        commands[:] = 0.0
        state[SENT_COUNT] = 0.0
    if abs(dt - period) > UNIFORM_TOLERANCE * period:
        model_gap(counters)
    dt = min(max(dt, 0.0), DT_MAX_PERIODS * period)
    m2_measured = m2
    m2 = m2 - offset[ESTIMATE]
    sent_count = int(state[SENT_COUNT])
    if math.isfinite(applied) and sent_count:     # the actuator check
        ok = 0.0
        for i in range(sent_count):
            if abs(applied - sent[i]) <= APPLIED_TOLERANCE * g.u_max:
                ok = 1.0
        state[ACTUATOR_OK] = ok
    model_observe(counters, angles, m1, m2)
    if state[MODE] != SAFE:                       # safety
        if not (math.isfinite(m1) and math.isfinite(m2) and math.isfinite(m3)
                and math.isfinite(m4)):
            state[BRAKING] = 0.0
            _go(state, events, t, SAFE, EVENT_NON_FINITE_STATE, m1, m2, m3, m4)
        elif abs(m1) > g.arm_limit:
            state[BRAKING] = 1.0
            _go(state, events, t, SAFE, EVENT_ARM_LIMIT, m1)
        elif state[MODE] == BALANCE:
            stop = _arm_stop(p_hat if g.online_model else model, g.swing_u_max, m1, m2, m3)
            if abs(stop) > g.arm_limit:
                state[BRAKING] = 1.0
                _go(state, events, t, SAFE, EVENT_ARM_STOP, m1, m3, stop)
    if state[MODE] != BALANCE:
        zero_offset_pause(offset)
    if state[MODE] != SAFE:
        q1, q2, dq1, dq2 = predict_state(model, commands, period, m1, m2, m3, m4)
    else:
        q1, q2, dq1, dq2 = m1, m2, m3, m4
    if state[MODE] == IDLE and state[AUTOSTART] != 0.0:
        _go(state, events, t, SWING_UP, EVENT_AUTOSTART)
    if state[MODE] == SWING_UP or state[MODE] == BALANCE:
        _supervise(g, state, events, swing, online, weights, gain, cost, model, t, q1, q2,
                   dq1, dq2, q_d, dq_d)

    has_law = False
    law = (0.0, math.nan, math.nan, math.nan, math.nan, math.nan, math.nan)
    torque = 0.0
    limit = g.swing_u_max
    mode = state[MODE]
    if mode == SWING_UP:
        m = p_hat if g.online_model else model
        torque = swing_up_torque(swing, m, g.swing_apex_gain, g.swing_energy_margin,
                                 g.swing_gain, g.swing_arm_kp, g.swing_arm_kd, g.swing_u_max,
                                 q1, q2, dq1, dq2)
    elif mode == BALANCE:
        law = _balance(g, state, events, weights, gain, cost, model, t, q1, q2, dq1, dq2,
                       q_d, dq_d, ddq_d, dt)
        has_law = True
        torque = law[0]
        limit = g.u_max
        m = p_hat if g.online_model else model
        zero_offset_update(offset, g.pendulum_offset_time, g.pendulum_offset_limit, m[2],
                           m[3], m[4], m[6], wrap_angle(m2_measured), m3, m4, period)
    elif mode == SAFE and state[BRAKING] != 0.0:
        if abs(m3) > BRAKE_RELEASE_SPEED:
            state[SLOW_SINCE] = math.nan
        elif math.isnan(state[SLOW_SINCE]):
            state[SLOW_SINCE] = t
        if not math.isnan(state[SLOW_SINCE]) and t - state[SLOW_SINCE] >= BRAKE_RELEASE_HOLD:
            state[BRAKING] = 0.0
            state[SLOW_SINCE] = math.nan
        else:
            torque = max(-g.swing_u_max, min(g.swing_u_max, -g.brake_gain * m3))
    if not math.isfinite(torque):
        state[BRAKING] = 0.0
        _go(state, events, t, SAFE, EVENT_NON_FINITE_TORQUE, torque, state[MODE])
        torque = 0.0
    # the torque the arm gets (the predictor's, whose model has no losses), the motor's (the
    # online model's, which learns the arm's friction) and the command that makes up for
    # the losses on the way (sent)
    net = torque
    motor = torque
    if state[MODE] == SWING_UP or state[MODE] == BALANCE:   # not after a non-finite torque
        coulomb = g.arm_friction_compensation
        if coulomb == 0.0 and g.model_friction_velocity > 0.0 and state[MODE] == BALANCE:
            coulomb = p_hat[FRICTION]
        motor_limit = max(limit - g.deadzone_compensation, 0.0)   # what the motor can give
        motor = max(-motor_limit, min(motor_limit,
                                      motor_torque(net, dq1, coulomb, g.friction_velocity)))
        torque = compensated_torque(net, dq1, coulomb, g.deadzone_compensation,
                                    g.friction_velocity, limit)
    record_command(commands, net)
    n = sent.shape[0]
    if sent_count < n:
        sent[sent_count] = torque
        state[SENT_COUNT] = sent_count + 1
    else:
        for i in range(n - 1):
            sent[i] = sent[i + 1]
        sent[n - 1] = torque
    model_record(counters, angles, om_sent, pending, normal, rhs, p_hat, p0, prior, tri,
                 g.om_span, g.om_stride, g.model_friction_velocity,
                 motor if g.model_friction_velocity > 0.0 else net, state[ACTUATOR_OK] != 0.0)
    w = weights[2]   # the norms of the weights as they are (none: (0, 0))
    wf_norm, wg_norm = weight_norm_pair(w, w.shape[0] // 2)
    return (torque, int(state[MODE]), has_law, law[1], law[2], law[3], law[4], law[5],
            law[6], wf_norm, wg_norm)
