# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
DC motor and amplifier: arm torque <-> DAQ output voltage.

Signal chain: DAQ analog output V [V] -> voltage amplifier (gain A) -> motor armature
voltage A V -> armature current i -> motor torque Kt i -> gear (ratio N, motor turns per arm
turn, losses neglected) -> arm torque tau = N Kt i. The armature inductance is neglected
(its time constant L/R is well under a millisecond, far below the 10 ms sample period), so
the current follows the voltage at once:

    A V = R i + Ke N q1'                        (armature loop; back-EMF of the motor at N q1')
    tau = N Kt i

which gives the two directions used by the driver and the simulated DAQ:

    voltage_for_torque:  V   = (R tau / (N Kt) + Ke N q1') / A
    torque_for_voltage:  tau = N Kt (A V - Ke N q1') / R

Signs: positive V gives positive tau at standstill, and positive tau accelerates the arm in
+q1 (REP-103, counter-clockwise seen from above); a motor wired the other way round is
corrected by the driver's `motor_polarity`, not here. With 0 V the motor is not idle: its
back-EMF brakes the arm with tau = -N^2 Kt Ke / R * q1' (`back_emf_damping`).

Defaults: the paper's rig has a Yaskawa Minertia 27 V / 70 W / 2000 rpm DC motor driving the
arm directly and a 24 V / 15 A amplifier. Without its datasheet at hand, the constants follow
from the rated point with an assumed 70 % efficiency: rated torque 70 W / 209 rad/s =
0.33 N m at 100 W / 27 V = 3.7 A -> Kt = Ke = 0.09 N m/A (= V s/rad); back-EMF at rated speed
18.8 V leaves 8.2 V across R at 3.7 A -> R = 2.2 ohm. The amplifier maps the card's +-10 V
onto its +-24 V supply (A = 2.4). At 24 V the stall current is 10.9 A (below the
amplifier's 15 A) and the stall torque 0.98 N m; the back-EMF damping is 0.0037 N m s/rad.
Replace them with the values of your motor's datasheet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from rip_core.params import param
from rip_model.errors import ParameterError


@dataclass(frozen=True)
class MotorParams:
    """DC motor, gear and voltage amplifier between the DAQ output and the arm."""

    torque_constant: float = param(0.09, 'motor torque constant Kt: torque per armature '
                                   'current', 'N m/A', 1e-4, 10.0, read_only=True)
    back_emf_constant: float = param(0.09, 'motor back-EMF constant Ke: armature voltage per '
                                     'motor speed', 'V s/rad', 1e-4, 10.0, read_only=True)
    armature_resistance: float = param(2.2, 'motor armature (terminal) resistance R', 'ohm',
                                       1e-3, 1000.0, read_only=True)
    gear_ratio: float = param(1.0, 'motor turns per arm turn N (1 = direct drive)', '1', 0.01,
                              1000.0, read_only=True)
    amplifier_gain: float = param(2.4, 'amplifier armature volts per DAQ output volt A',
                                  'V/V', 0.01, 100.0, read_only=True)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise ParameterError(f'{f.name} must be a finite number > 0, got {value!r}')

    @property
    def torque_per_volt(self) -> float:
        """Arm torque per DAQ output volt at standstill, A Kt N / R [N m/V]."""
        return self.amplifier_gain * self.torque_constant * self.gear_ratio \
            / self.armature_resistance

    @property
    def back_emf_damping(self) -> float:
        """Braking torque per arm speed with the output at 0 V, N^2 Kt Ke / R [N m s/rad]."""
        return self.gear_ratio ** 2 * self.torque_constant * self.back_emf_constant \
            / self.armature_resistance


def voltage_for_torque(motor: MotorParams, torque: float, arm_velocity: float) -> float:
    """DAQ output voltage [V] for the motor to apply `torque` [N m] at arm speed q1' [rad/s]."""
    m = motor
    current = torque / (m.gear_ratio * m.torque_constant)
    return (m.armature_resistance * current
            + m.back_emf_constant * m.gear_ratio * arm_velocity) / m.amplifier_gain


def torque_for_voltage(motor: MotorParams, volts: float, arm_velocity: float) -> float:
    """Arm torque [N m] the motor applies at DAQ output `volts` [V] and arm speed q1' [rad/s]."""
    m = motor
    current = (m.amplifier_gain * volts
               - m.back_emf_constant * m.gear_ratio * arm_velocity) / m.armature_resistance
    return m.gear_ratio * m.torque_constant * current
