# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Bench bring-up checks on the DAQ: live encoder readings, a motor pulse, first contact.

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

First-contact checks, each a CheckResult (pass, fail or skipped; what was found; what to do):

    timing         the card's clock at each rate for a while (2 minutes by default), the loop
                   the driver runs (wait, read, write 0 V): hardware timing granted, no
                   NI-DAQmx error, late cycles at most LATE_SHARE of the cycles
    revolution     a joint turned one revolution by hand reads 2 pi (within REVOLUTION_TOLERANCE):
                   the encoder's pulses per rev and direction, from what it read
    skipped-edges  with the motor output looped back to an analog input (the clock task's
                   channel, so each edge latches the output): two voltages written over a
                   skipped stretch of edges; the first read after it tells whether a HWTSP
                   read returns the oldest unread sample or the newest, and the driver's reads
                   must end on the newest either way
    output-zero    the loopback reads 0 V (within ZERO_TOLERANCE) before the driver opens the
                   card, after a holder process closes it orderly, and after it is SIGKILLed
                   with a voltage on the output (the output guard's 0 V)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from typing import Callable

from rip_driver.daq import DaqBackend
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import RipDriverError
from rip_model.dynamics import accelerations
from rip_model.params import PlantParams

MOVE_THRESHOLD_COUNTS = 2  # counts a joint must move before its direction counts as seen
MAX_PULSE_VOLTS = 3.0      # DAQ output volts; a bench check needs no more
MAX_PULSE_SECONDS = 1.0
LATE_SHARE = 1e-3             # late cycles a rate may have and still pass, of all cycles
REVOLUTION_TOLERANCE = 0.02   # of a revolution: where a hand puts a joint back to its mark
ZERO_TOLERANCE = 0.02         # V: AI noise and offset of a loopback at 0 V
SKIP_PERIODS = 3              # edges without a wait in the skipped-edge check, per voltage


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


@dataclass(frozen=True)
class CheckResult:
    name: str
    status: str      # 'pass', 'fail' or 'skipped'
    found: str       # what the check measured
    advice: str = ''  # what to do about it ('' when nothing)


def timing_check(open_daq: Callable[[float], DaqBackend], rates: list[float],
                 seconds: float) -> CheckResult:
    """Run the driver's cycle (wait, read, write 0 V) on the card's clock at each rate."""
    lines, failed = [], []
    for rate in rates:
        cycles = late = missed = 0
        try:
            with open_daq(rate) as daq:
                if daq.clock.timing != 'hardware':
                    failed.append(f'{rate:g} Hz: {daq.clock.timing} timing'
                                  + (f' ({daq.timing_note})' if daq.timing_note else ''))
                    continue
                for _ in range(max(1, round(seconds * rate))):
                    daq.wait_for_next_sample()
                    daq.read_counts()
                    daq.write_voltage(0.0)
                    cycles += 1
                late, missed = daq.clock.late_cycles, daq.clock.missed_samples
        except RipDriverError as exc:
            failed.append(f'{rate:g} Hz: after {cycles} cycles: {exc}')
            continue
        lines.append(f'{rate:g} Hz: {cycles} cycles, {late} late, {missed} missed')
        if late > LATE_SHARE * cycles:
            failed.append(f'{rate:g} Hz: {late} late cycles of {cycles}')
    found = '; '.join(lines + failed)
    if failed:
        return CheckResult('timing', 'fail', found,
                           'a DAQmx error: read its text (NI MAX, the card seated and seen); '
                           'late cycles: run the driver at a lower sample_rate, give it '
                           'SCHED_FIFO (realtime_priority, an rtprio limit), unload the PC')
    return CheckResult('timing', 'pass', found)


def revolution_check(joint: str, travel: float, pulses_per_rev: int) -> CheckResult:
    """Judge `travel` [rad] of `joint` turned one revolution counter-clockwise by hand."""
    turns = travel / (2.0 * math.pi)
    found = f'{joint}: {travel:+.4f} rad = {turns:+.3f} revolutions'
    name = f'revolution ({joint})'
    if abs(turns - 1.0) <= REVOLUTION_TOLERANCE:
        return CheckResult(name, 'pass', found)
    if abs(turns + 1.0) <= REVOLUTION_TOLERANCE:
        return CheckResult(name, 'fail', found, f'flip {joint}_encoder_direction (if it '
                           'was turned counter-clockwise)')
    if abs(turns) < 0.5 / pulses_per_rev:
        return CheckResult(name, 'fail', found, f'the {joint} encoder did not count: check '
                           'its supply and its A / B wiring to the counter')
    actual = round(pulses_per_rev * abs(turns))
    return CheckResult(name, 'fail', found,
                       f'with {joint}_encoder_pulses_per_rev {pulses_per_rev} one revolution '
                       f'reads {abs(turns):.3f}: the encoder has about {actual} pulses per rev '
                       f'(set {joint}_encoder_pulses_per_rev) - or turn it exactly once')


def skipped_edge_check(daq: DaqBackend, low: float, high: float,
                       sleep_s: Callable[[float], None] = time.sleep) -> CheckResult:
    """
    Write `low`, skip SKIP_PERIODS edges, write `high`, skip as many; read (module doc).

    `daq` is open, hardware-timed, with its loopback input wired to the motor output.
    """
    if daq.clock.timing != 'hardware' or not daq.config.loopback_input:
        return CheckResult('skipped-edges', 'skipped', 'needs hardware timing and a loopback',
                           'wire the motor output to an analog input and pass --loopback-input')
    period = daq.config.sample_period
    daq.wait_for_next_sample()
    daq.write_voltage(low)
    sleep_s(SKIP_PERIODS * period)
    daq.write_voltage(high)
    sleep_s(SKIP_PERIODS * period)
    tick = daq.wait_for_next_sample()
    daq.write_voltage(0.0)
    first, newest = daq.loopback_reads
    if first is None:
        what = 'the first read reported three or more missed sample clocks (-201027)'
    else:
        semantics = 'oldest unread' if abs(first - low) < abs(first - high) else 'newest'
        what = (f'the first read gave {first:+.3f} V (a HWTSP read returns the {semantics} '
                'sample)')
    found = f'after {tick.missed} skipped edges {what}, the last {newest:+.3f} V'
    if not tick.late or abs(newest - high) > ZERO_TOLERANCE:
        return CheckResult('skipped-edges', 'fail', found,
                           'the reads after a late cycle did not end on the newest sample: run '
                           'with timing:=software and report it with this output')
    return CheckResult('skipped-edges', 'pass', found)


def output_zero_check(read_output: Callable[[], float],
                      hold: Callable[[str], None]) -> CheckResult:
    """
    Check the loopback at 0 V at start, after an orderly close and a SIGKILL (module doc).

    `read_output()` reads the loopback with no DAQ open; `hold(end)` runs a process that
    opens the DAQ with its output guard, holds a voltage, and ends by `end` ('close' or
    'kill'), and returns once it and its guard are gone.
    """
    readings = [('at start', read_output())]
    for end, when in (('close', 'after an orderly close'), ('kill', 'after a SIGKILL')):
        hold(end)
        readings.append((when, read_output()))
    found = ', '.join(f'{when} {volts:+.3f} V' for when, volts in readings)
    bad = [when for when, volts in readings if abs(volts) > ZERO_TOLERANCE]
    if not bad:
        return CheckResult('output-zero', 'pass', found)
    if bad == ['at start']:
        return CheckResult('output-zero', 'fail', found,
                           'the output held a voltage before the driver opened the card (left '
                           'by another program): the driver writes 0 V at open, but find what '
                           'wrote it')
    return CheckResult('output-zero', 'fail', found,
                       'the motor output is not at 0 V after the driver is gone: do not run '
                       'the rig; keep the hardware e-stop at hand and report this output')
