# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The driver's safety layer: what voltage the motor actually gets for the latest torque command.

Each cycle `SafetyLayer.output` decides, in this order of precedence:

1. a latched fault (arm soft limit) -> 0 V until `reset` is called with the arm back inside;
2. |q1| > arm_soft_limit -> latch the fault, 0 V;
3. torque not enabled (the driver's lifecycle state is not active): while braking after
   `disable`, the torque -brake_damping q1' (clamped to +-torque_limit) until the arm is at
   rest (|q1'| < REST_SPEED) or brake_timeout has passed, then 0 V; commands are ignored
   until `enable`;
4. the last command was not finite -> 0 V until the next finite command;
5. watchdog: no command within `watchdog_timeout` -> 0 V (rip_core.command_guard.CommandGuard,
   the same guard the simulated plant uses);
6. otherwise the command clamped to +-torque_limit, turned into a voltage through the motor
   model (rip_model.motor), clamped to +-voltage_limit, times `motor_polarity`.

"0 V" is the output's safe state: the amplifier then drives nothing and the motor's back-EMF
brakes the arm. The reported applied torque is the torque the driver drives the arm with:
the command after the limits (the motor model's torque at the clamped voltage when the
voltage limit bites), and 0 whenever the output is at 0 V for safety. The back-EMF braking
at 0 V (-N^2 Kt Ke / R * q1', a few mN m) is a property of the motor, like friction, and is
not counted as applied torque.

Thread safety: commands, resets and limit changes may come from other threads than the cycle.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, fields

from rip_core.command_guard import CommandGuard
from rip_core.params import param
from rip_driver.errors import DriverParameterError
from rip_model.motor import MotorParams, torque_for_voltage, voltage_for_torque
from rip_msgs.names import INACTIVE_FAULT_PREFIX, WATCHDOG_FAULT_PREFIX

MAX_WATCHDOG_TIMEOUT = 0.05  # s; a longer silence from the controller is never tolerated
REST_SPEED = 0.05            # rad/s; braking ends once |q1'| is below
DISABLED_FAULT = f'{INACTIVE_FAULT_PREFIX} torque not enabled (driver not active), output 0 V'
BRAKING_FAULT = f'{INACTIVE_FAULT_PREFIX} braking the arm to rest (driver deactivating)'


@dataclass(frozen=True)
class SafetyLimits:
    """Limits of the driver's output; all are magnitudes, applied symmetrically."""

    torque_limit: float = param(1.0, "largest |arm torque| applied (about the motor's stall)",
                                'N m', 0.0, 10.0)
    voltage_limit: float = param(10.0, 'largest |DAQ output voltage|, <= output_range', 'V',
                                 0.0, 10.0)
    arm_soft_limit: float = param(3.0, '|q1| beyond this latches a fault and zeroes the output '
                                  'until driver/reset', 'rad', 0.0, 100.0)
    watchdog_timeout: float = param(0.02, 'no torque_cmd for longer -> output 0 V; default 2 '
                                    'sample periods, at least 1 period', 's', 0.0,
                                    MAX_WATCHDOG_TIMEOUT)
    brake_damping: float = param(0.2, 'braking on deactivate: arm torque -brake_damping * q1\' '
                                 '(clamped to torque_limit)', 'N m s/rad', 0.0, 100.0)
    brake_timeout: float = param(2.0, 'braking on deactivate ends at rest or after this long',
                                 's', 0.0, 30.0)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise DriverParameterError(f'{f.name} must be a finite number > 0, got {value!r}')
        if self.watchdog_timeout > MAX_WATCHDOG_TIMEOUT:
            raise DriverParameterError(
                f'watchdog_timeout must be at most {MAX_WATCHDOG_TIMEOUT} s, '
                f'got {self.watchdog_timeout!r}')


@dataclass(frozen=True)
class Output:
    """What one cycle applies."""

    volts: float    # DAQ output voltage to write, motor polarity included  [V]
    torque: float   # applied arm torque, 0 while the output is held at 0 V  [N m]
    fault: str      # '' when driving the command, else why not (0 V, or braking)


class SafetyLayer:
    """Watchdog, limits and the latched arm soft limit between torque_cmd and the DAQ output."""

    def __init__(self, limits: SafetyLimits, motor: MotorParams, motor_polarity: int = 1) -> None:
        if motor_polarity not in (1, -1):
            raise DriverParameterError(f'motor_polarity must be +1 or -1, got {motor_polarity!r}')
        self.motor = motor
        self.motor_polarity = motor_polarity
        self.limits = limits
        self._guard = CommandGuard(limits.watchdog_timeout, limits.torque_limit)
        self._lock = threading.Lock()
        self._latched_fault = ''
        self._command_fault = ''
        self._enabled = False
        self._brake_until: float | None = None   # monotonic end of the braking [s]

    @property
    def latched_fault(self) -> str:
        return self._latched_fault

    @property
    def braking(self) -> bool:
        """Whether the output still brakes the arm after `disable`."""
        return self._brake_until is not None

    def enable(self) -> None:
        """Let torque commands through, from the next command on (none registered before)."""
        with self._lock:
            self._guard.clear()
            self._command_fault = ''
            self._enabled, self._brake_until = True, None

    def disable(self, now_s: float, brake: bool = True) -> None:
        """Stop taking commands at monotonic time `now_s` [s]; brake the arm to rest first."""
        with self._lock:
            was_enabled, self._enabled = self._enabled, False
            self._brake_until = (now_s + self.limits.brake_timeout if brake and was_enabled
                                 else None)

    def set_limits(self, limits: SafetyLimits) -> None:
        """Apply new limits from the next cycle on (a latched fault stays latched)."""
        with self._lock:
            self._guard.set_limits(limits.watchdog_timeout, limits.torque_limit)
            self.limits = limits

    def command(self, torque: float, now_s: float) -> str:
        """Register a torque command [N m] at monotonic time `now_s` [s]; '' or its fault."""
        with self._lock:
            if not self._enabled:
                return ''
            if self._guard.command(torque, now_s):
                self._command_fault = ''
            else:
                self._command_fault = f'{self._guard.last_fault}, output 0 V'
            return self._command_fault

    def output(self, now_s: float, arm_angle: float, arm_velocity: float) -> Output:
        """Return the output now, from the latest arm angle q1 [rad] and arm speed q1' [rad/s]."""
        with self._lock:
            limits = self.limits
            if not self._latched_fault and abs(arm_angle) > limits.arm_soft_limit:
                self._latched_fault = (
                    f'arm soft limit: q1 = {arm_angle:+.3f} rad is beyond '
                    f'+-{limits.arm_soft_limit:.3f} rad, output 0 V until reset')
            if self._latched_fault:
                self._brake_until = None
                return Output(0.0, 0.0, self._latched_fault)
            if not self._enabled:
                return self._brake(now_s, arm_velocity)
            fault = self._command_fault
            if not fault and self._guard.is_stale(now_s):
                fault = (f'{WATCHDOG_FAULT_PREFIX} no torque command within '
                         f'{limits.watchdog_timeout * 1e3:.0f} ms, output 0 V')
            if fault:
                return Output(0.0, 0.0, fault)
            return self._drive(self._guard.output(now_s), arm_velocity, '')

    def _brake(self, now_s: float, arm_velocity: float) -> Output:
        """Output 3 of the module doc (the lock held)."""
        if self._brake_until is not None and (now_s >= self._brake_until
                                              or abs(arm_velocity) < REST_SPEED):
            self._brake_until = None
        if self._brake_until is None:
            return Output(0.0, 0.0, DISABLED_FAULT)
        limit = self.limits.torque_limit
        torque = min(max(-self.limits.brake_damping * arm_velocity, -limit), limit)
        return self._drive(torque, arm_velocity, BRAKING_FAULT)

    def _drive(self, torque: float, arm_velocity: float, fault: str) -> Output:
        """Return the output for arm torque `torque` [N m] within the voltage limit (lock held)."""
        volts = voltage_for_torque(self.motor, torque, arm_velocity)
        if abs(volts) > self.limits.voltage_limit:
            volts = math.copysign(self.limits.voltage_limit, volts)
            torque = torque_for_voltage(self.motor, volts, arm_velocity)
        return Output(self.motor_polarity * volts, torque, fault)

    def reset(self, arm_angle: float) -> tuple[bool, str]:
        """
        Clear a latched fault if the arm (at q1 [rad]) is back inside the soft limit.

        The command is forgotten as well: the output stays at 0 V until the next torque_cmd.
        Returns (success, message for the user).
        """
        with self._lock:
            if not self._latched_fault:
                return True, 'no latched fault'
            if abs(arm_angle) > self.limits.arm_soft_limit:
                return False, (
                    f'arm at q1 = {arm_angle:+.3f} rad is still beyond the soft limit '
                    f'+-{self.limits.arm_soft_limit:.3f} rad: move it back by hand (the motor '
                    'is at 0 V) or raise arm_soft_limit, then reset again')
            cleared, self._latched_fault, self._command_fault = self._latched_fault, '', ''
            self._guard.clear()
            return True, f'cleared: {cleared}'
