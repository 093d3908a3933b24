"""Mode supervisor and the complete controller: swing-up, balance/tracking, safety.

Modes and transitions (every transition carries a reason):

    IDLE --start / autostart--> SWING_UP   (or straight to BALANCE when already upright)
    SWING_UP --|q2| < catch_angle and |q2'| < catch_velocity--> BALANCE  (weights reset to W0)
    BALANCE --|q2| > fall_angle--> SWING_UP                               ("fell")
    any --non-finite state, |q1| > arm_limit, non-finite torque, fault()--> SAFE  (zero torque)
    SAFE --reset--> IDLE

q2 is wrapped to (-pi, pi] for all angle tests. Torque in SAFE and IDLE is exactly 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from rip_controller.gains import ControllerParams
from rip_controller.laws import LawOutput, make_law
from rip_controller.swingup import swing_up_torque
from rip_controller.tracking import wrap_angle
from rip_msgs.names import MODES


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


class Controller:
    """Supervisor + swing-up + balance law. Call `step` once per control period."""

    def __init__(self, params: ControllerParams | None = None, autostart: bool = True) -> None:
        self.params = params or ControllerParams()
        self.autostart = autostart
        self.mode = Mode.IDLE
        self.transitions: list[Transition] = []
        self.law = make_law(self.params)

    def set_params(self, params: ControllerParams) -> None:
        """New parameters take effect at the next step; a new network structure or law
        re-initialises the weights."""
        rebuild = _structure(params) != _structure(self.params)
        self.params = params
        if rebuild:
            self.law = make_law(params)

    def _go(self, t: float, target: Mode, reason: str, out: list[Transition]) -> None:
        if target is not self.mode:
            tr = Transition(t, self.mode, target, reason)
            self.transitions.append(tr)
            out.append(tr)
            self.mode = target

    def start(self, t: float) -> list[Transition]:
        out: list[Transition] = []
        if self.mode is Mode.IDLE:
            self._go(t, Mode.SWING_UP, 'started', out)
        return out

    def fault(self, t: float, reason: str) -> list[Transition]:
        """Go SAFE (zero torque) for a reason seen outside the state, e.g. a stale input."""
        out: list[Transition] = []
        self._go(t, Mode.SAFE, reason, out)
        return out

    def reset(self, t: float, reason: str = 'reset requested') -> list[Transition]:
        """Re-arm: back to IDLE with the weights at W0 (leaves SAFE)."""
        out: list[Transition] = []
        self.law.reset(self.params)
        self._go(t, Mode.IDLE, reason, out)
        return out

    def step(self, t: float, state, reference, dt: float) -> ControlOutput:
        """Torque for measured state (q1, q2, dq1, dq2) and reference (q_d, q_d', q_d'')."""
        p = self.params
        out: list[Transition] = []
        if self.mode is not Mode.SAFE:
            if not (math.isfinite(state[0]) and math.isfinite(state[1])
                    and math.isfinite(state[2]) and math.isfinite(state[3])):
                self._go(t, Mode.SAFE, f'non-finite state {tuple(state)}', out)
            elif abs(state[0]) > p.arm_limit:
                self._go(t, Mode.SAFE, f'arm angle {state[0]:.3f} rad beyond arm_limit '
                                       f'{p.arm_limit:.3f} rad', out)
        if self.mode is Mode.IDLE and self.autostart:
            self._go(t, Mode.SWING_UP, 'autostart', out)
        q2 = wrap_angle(state[1]) if math.isfinite(state[1]) else math.nan
        if self.mode is Mode.SWING_UP and abs(q2) < p.catch_angle and abs(state[3]) < p.catch_velocity:
            self.law.reset(p)
            self._go(t, Mode.BALANCE, f'caught: |q2|={abs(q2):.3f} < {p.catch_angle} rad, '
                                      f'|dq2|={abs(state[3]):.2f} < {p.catch_velocity} rad/s', out)
        elif self.mode is Mode.BALANCE and abs(q2) > p.fall_angle:
            self._go(t, Mode.SWING_UP, f'fell: |q2|={abs(q2):.3f} > fall_angle {p.fall_angle} rad',
                     out)

        law_out = None
        torque = 0.0
        if self.mode is Mode.SWING_UP:
            torque = swing_up_torque(p, state)
        elif self.mode is Mode.BALANCE:
            law_out = self.law.step(p, state, reference, dt)
            torque = law_out.torque
        if not math.isfinite(torque):
            self._go(t, Mode.SAFE, f'non-finite torque {torque!r} in {self.mode.value}', out)
            torque = 0.0
        return ControlOutput(torque, self.mode, law_out, self.law.weight_norms, out)
