# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The motor from the driver's recorded volts: what volts and angles can tell, and the fit.

On the rig the arm torque is not measured: joint_states' effort is the driver's own model
(rip_model.motor) of the torque it meant to apply. What the card really puts out is the
voltage V (driver/voltage), and the motor turns it into

    tau = A Kt N / R * V  -  Kt Ke N^2 / R * q1'  =  a V - b q1'

(amplifier gain A, torque constant Kt, back-EMF constant Ke, resistance R, gear ratio N).
With the regressor of rip_model.regressor the equations of motion become

    arm       Y_a(q) P + P6 q1' = a V - b q1'
    pendulum  Y_p(q) P          = 0

What volts and angles alone determine:
  * nothing absolute: scaling P, a and b by one factor leaves both rows true. Only ratios are
    identifiable: P1..P5, P7 per torque per volt, i.e. P_i / a [V s^2/rad, V], and
    (P6 + b) / a. One absolute number must come from outside: here the torque per volt
    a = A Kt N / R of the datasheet (a known mass or inertia would do as well).
  * not P6 and b apart: the arm's viscous friction and the back-EMF braking are both a torque
    proportional to q1' (the armature inductance, which would tell them apart, acts far above
    the sample rate). Only the total arm damping D = P6 + b is seen; b = Kt Ke N^2 / R is
    taken from the datasheet and P6 = D - b.
  * A, Kt, R and N individually, and Kt against Ke: they enter only through a and b.

So `identify_with_motor` fits P with the arm torque a V of the datasheet's a (the back-EMF
lands in the fitted P6, as D) and then subtracts the datasheet's b. The result is a P in the
datasheet's torque scale: the driver, given the same motor constants, then turns the
controller's torque into the volts that produce it on the rig, and the plant's P is the twin
of what the controller sees. Unlike the fit from effort, this does not depend on the motor
constants the driver happened to run with during the recording. A datasheet that is off
by a factor in a scales P1..P5, P7 and D by the same factor (the controller's torque is then
on that scale too, which the adaptive law absorbs); a wrong b shifts P6 by the error.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from rip_ident.errors import FitError, RecordingError
from rip_ident.fit import FitResult, identify
from rip_ident.recording import Recording
from rip_model.motor import MotorParams

MIN_VOLTS_FRACTION = 0.9   # at least this share of the samples must have their voltage
MOTOR_NAMES = tuple(f.name for f in fields(MotorParams))  # = the driver's parameter names


@dataclass(frozen=True)
class MotorResult:
    """The motor part of a fit from volts."""

    datasheet: MotorParams
    polarity: int                 # the driver's motor_polarity: volts * polarity drives +q1
    torque_per_volt: float        # a = A Kt N / R, from the datasheet  [N m/V]
    back_emf_damping: float       # b = Kt Ke N^2 / R, from the datasheet  [N m s/rad]
    total_damping: float          # D = P6 + b, identified  [N m s/rad]
    total_damping_ci: float       # its 95 % half-width

    def as_json(self) -> dict:
        return {**{n: getattr(self.datasheet, n) for n in MOTOR_NAMES},
                'motor_polarity': self.polarity, 'torque_per_volt': self.torque_per_volt,
                'back_emf_damping': self.back_emf_damping, 'total_damping': self.total_damping,
                'total_damping_ci': self.total_damping_ci}


def volts_recording(rec: Recording, motor: MotorParams, polarity: int = 1) -> Recording:
    """
    `rec` with the arm torque a * polarity * V in place of the effort.

    Samples without a recorded voltage are dropped (the fit treats them as lost samples).
    """
    if rec.volts is None:
        raise RecordingError(f'{rec.source}: no driver/voltage in the recording: the motor '
                             'needs the volts the driver wrote (record a `rip launch rig` set)')
    have = np.isfinite(rec.volts)
    if have.mean() < MIN_VOLTS_FRACTION:
        raise RecordingError(f'{rec.source}: driver/voltage is missing for '
                             f'{100 * (1 - have.mean()):.0f} % of the joint_states samples')
    torque = motor.torque_per_volt * polarity * rec.volts[have]
    return Recording(rec.t[have], rec.q1[have], rec.q2[have], torque,
                     rec.phases, rec.source, rec.volts[have])


def identify_with_motor(recordings: list[Recording], motor: MotorParams, polarity: int = 1,
                        **fit_options) -> FitResult:
    """
    P1..P7 from the recorded volts through the datasheet `motor` (see the module doc).

    The result carries `motor` (MotorResult). FitError when the datasheet's back-EMF braking
    exceeds the total arm damping the recordings show.
    """
    if polarity not in (1, -1):
        raise FitError(f'motor_polarity must be +1 or -1, got {polarity!r}')
    try:
        result = identify([volts_recording(r, motor, polarity) for r in recordings],
                          **fit_options)
    except FitError as exc:
        raise FitError(f'{exc} (from the volts with motor_polarity {polarity:+d}: a motor '
                       'wired the other way round gives negative P)') from None
    total, b = result.P['P6'], motor.back_emf_damping
    if total < b:
        raise FitError(f'the datasheet\'s back-EMF braking N^2 Kt Ke / R = {b:.4g} N m s/rad '
                       f'exceeds the total arm damping the recordings show '
                       f'({total:.4g} N m s/rad): check Ke, R and N')
    result.P = {**result.P, 'P6': total - b}
    result.motor = MotorResult(motor, polarity, motor.torque_per_volt, b, total, result.ci['P6'])
    return result
