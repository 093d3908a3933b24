# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Bench bring-up checks on an opened DAQ backend: live encoder readings and a motor pulse.

The pulse test applies a short, small voltage that should give positive arm torque (motor
polarity included) to the pendulum hanging at rest and watches which way each joint moves
first. The expected directions come from the plant model (rip_model.dynamics.accelerations at
hanging with u > 0): the arm accelerates in +q1 and, at hanging, the pendulum in +q2 too
(q2'' = P3 u / det M > 0 because cos q2 = -1). Comparing the two first motions tells which
sign is wrong:

    arm  pendulum   verdict
    ok   ok         wiring signs agree with the model
    no   no         flip motor_polarity (the encoders agree with each other: torque reversed)
    no   ok         flip arm_encoder_direction
    ok   no         flip pendulum_encoder_direction

A mirror-image rig (both encoders and the motor reversed) passes this test: only turning the
arm by hand tells the absolute direction (REP-103: counter-clockwise seen from above is +q1),
which is why the live reading comes first.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from rip_driver.daq import DaqBackend
from rip_driver.encoders import EncoderChannel
from rip_model.dynamics import accelerations
from rip_model.params import PlantParams

MOVE_THRESHOLD_COUNTS = 2  # counts a joint must move before its direction counts as seen
MAX_PULSE_VOLTS = 3.0      # DAQ output volts; a bench check needs no more
MAX_PULSE_SECONDS = 1.0


@dataclass(frozen=True)
class EncoderSample:
    time_s: float    # since the first sample  [s]
    arm: float       # q1 [rad]
    pendulum: float  # q2 [rad]


@dataclass(frozen=True)
class PulseResponse:
    volts: float                # DAQ output voltage of the pulse, polarity included  [V]
    arm_direction: int          # sign of the arm's first motion, 0 = did not move
    pendulum_direction: int     # sign of the pendulum's first motion, 0 = did not move
    arm_travel: float           # q1 change over the pulse  [rad]
    pendulum_travel: float      # q2 change over the pulse  [rad]


@dataclass(frozen=True)
class Verdict:
    ok: bool
    message: str


def read_encoders(daq: DaqBackend, arm: EncoderChannel, pendulum: EncoderChannel,
                  duration_s: float) -> list[EncoderSample]:
    """Read the encoder angles at every sample for `duration_s` (the output stays at 0 V)."""
    samples: list[EncoderSample] = []
    period = daq.config.sample_period
    first_index = None
    for _ in range(max(1, round(duration_s / period))):
        tick = daq.wait_for_next_sample()
        a, p = daq.read_counts()
        daq.write_voltage(0.0)
        first_index = tick.index if first_index is None else first_index
        samples.append(EncoderSample((tick.index - first_index) * period, arm.angle(a),
                                     pendulum.angle(p)))
    return samples


def pulse_test(daq: DaqBackend, arm: EncoderChannel, pendulum: EncoderChannel,
               volts: float, duration_s: float) -> PulseResponse:
    """Hold `volts` for `duration_s`, then 0 V (also on any error); report the first motions."""
    thresholds = (MOVE_THRESHOLD_COUNTS * 2.0 * math.pi / arm.counts_per_rev,
                  MOVE_THRESHOLD_COUNTS * 2.0 * math.pi / pendulum.counts_per_rev)
    directions = [0, 0]
    daq.wait_for_next_sample()
    a, p = daq.read_counts()
    start = (arm.angle(a), pendulum.angle(p))
    now = start
    try:
        daq.write_voltage(volts)
        for _ in range(max(1, round(duration_s / daq.config.sample_period))):
            daq.wait_for_next_sample()
            a, p = daq.read_counts()
            now = (arm.angle(a), pendulum.angle(p))
            for joint in (0, 1):
                travel = now[joint] - start[joint]
                if not directions[joint] and abs(travel) >= thresholds[joint] - 1e-12:
                    directions[joint] = 1 if travel > 0.0 else -1
    finally:
        daq.write_voltage(0.0)
    return PulseResponse(volts, directions[0], directions[1], now[0] - start[0],
                         now[1] - start[1])


def expected_directions(plant: PlantParams = PlantParams()) -> tuple[int, int]:
    """Signs of (q1'', q2'') for positive arm torque with the pendulum hanging at rest."""
    a1, a2 = accelerations(plant, (0.0, math.pi, 0.0, 0.0), 1.0)
    return (1 if a1 > 0.0 else -1), (1 if a2 > 0.0 else -1)


def judge(response: PulseResponse, expected: tuple[int, int]) -> Verdict:
    """Return what the pulse says about motor_polarity and the two encoder directions."""
    moved = (response.arm_direction, response.pendulum_direction)
    if not moved[0]:
        return Verdict(False, 'the arm did not move: check that the amplifier is powered and '
                              'enabled, the motor and arm encoder wiring, or use a larger pulse')
    if not moved[1]:
        return Verdict(False, 'the pendulum encoder did not change while the arm moved: check '
                              'its wiring (and that the pendulum hangs free)')
    arm_ok, pendulum_ok = moved[0] == expected[0], moved[1] == expected[1]
    if arm_ok and pendulum_ok:
        return Verdict(True, 'positive torque turns the arm positive and the pendulum encoder '
                             'sign agrees with the model')
    if not arm_ok and not pendulum_ok:
        return Verdict(False, 'flip motor_polarity: the torque is reversed (both encoders '
                              'agree with each other)')
    if not arm_ok:
        return Verdict(False, 'flip arm_encoder_direction: the arm reads the opposite way to '
                              'the pendulum')
    return Verdict(False, 'flip pendulum_encoder_direction: the pendulum reads the opposite '
                          'way to the arm')
