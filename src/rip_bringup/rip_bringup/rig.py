# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip rig check`: bench bring-up of the rig, without ROS.

1. lists the DAQ devices the backend sees;
2. opens the channels (arm encoder, pendulum encoder, motor output), which verifies them;
3. reads both encoders live for --read-time seconds: turn the arm by hand counter-clockwise
   seen from above and q1 must increase (REP-103), swing the pendulum and q2 must change;
4. only after an explicit "y" at the prompt, or with --yes, gives the motor a short small
   voltage pulse (--pulse-voltage V for --pulse-time s, then 0 V) and checks that positive
   torque turns the arm positive and that the pendulum encoder's sign agrees with the model
   (rip_driver.rig_check); it reports which driver parameter to flip if not.

First contact with a card (--first-contact, or some of them with --checks), each with what
it found and what to do (rip_driver.rig_check):

- output-zero: with the motor output wired to an analog input (--loopback-input), 0 V at
  start, after a holder process closed the card, and after it was killed with a voltage
  on (the output guard); asks first, as the pulse does;
- timing: the card's clock at each --timing-rates for --timing-seconds (2 minutes):
  hardware timing granted, no clock error, late cycles counted;
- revolution: turn each joint one revolution by hand (counter-clockwise seen from above
  for the arm, from the front for the pendulum) to its mark: it reads 2 pi;
- skipped-edges: with the loopback, what a read returns after skipped edges, and that the
  driver's reads end on the newest sample.

Start with the pendulum hanging at rest and the arm away from its end stops. The direction
options take the values you intend to give the driver (arm_encoder_direction,
pendulum_encoder_direction, motor_polarity), so a flip can be confirmed before it goes into
the driver's parameters. Exit code 0 when every check passed (or was declined or skipped),
1 when a check failed (a sign to flip, a joint that did not move, a first-contact check), 2 on
an error (e.g. no NI-DAQmx).
"""

from __future__ import annotations

import argparse
import math
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

from rip_bringup.errors import RipToolError, UsageError
from rip_bringup.exit_codes import ExitCode, not_met
from rip_driver import rig_check
from rip_driver.backends import BACKENDS, make_daq, read_output_loopback
from rip_driver.daq import DaqBackend, DaqConfig
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import DaqDriverMissingError
from rip_driver.output_guard import OutputGuard
from rip_driver.rig_check import CheckResult
from rip_driver.voltage_log import zero_voltage_log

FIRST_CONTACT = ('output-zero', 'timing', 'revolution', 'skipped-edges')
HOLD_TIMEOUT_S = 30.0   # the holder process and its guard are gone within this


class RigError(RipToolError):
    """The DAQ driver is missing: the message says how to run the check without the card."""


def add_parser(subparsers) -> None:
    rig = subparsers.add_parser('rig', help='bench bring-up of the rig (DAQ, encoders, motor)',
                                description='Bench tools for the rig.')
    rig_commands = rig.add_subparsers(dest='rig_command', metavar='RIG_COMMAND')
    rig_commands.required = True
    p = rig_commands.add_parser(
        'check', help='list devices, read the encoders, pulse the motor to check the signs',
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--backend', choices=BACKENDS, default='nidaqmx',
                   help='the NI card (default) or the simulated rig')
    p.add_argument('--yes', action='store_true',
                   help='give the motor pulse without asking for confirmation')
    p.add_argument('--arm-counter', default='Dev1/ctr0', help='arm encoder counter')
    p.add_argument('--pendulum-counter', default='Dev1/ctr1', help='pendulum encoder counter')
    p.add_argument('--motor-output', default='Dev1/ao0', help='analog output to the amplifier')
    p.add_argument('--amplifier-enable-line', default='',
                   help="the driver's amplifier_enable_line, e.g. Dev1/port0/line0: raised only "
                        'while a check drives the motor')
    for joint in ('arm', 'pendulum'):
        p.add_argument(f'--{joint}-pulses-per-rev', type=int, default=1000,
                       help=f'the driver parameter {joint}_encoder_pulses_per_rev: {joint} '
                            'encoder pulses per revolution (default 1000)')
    for name in ('arm-encoder-direction', 'pendulum-encoder-direction', 'motor-polarity'):
        p.add_argument(f'--{name}', type=int, choices=(1, -1), default=1,
                       help=f'the driver parameter {name.replace("-", "_")} to check (default 1)')
    p.add_argument('--sample-rate', type=float, default=100.0, help='sample rate in Hz')
    p.add_argument('--read-time', type=float, default=2.0,
                   help='seconds of live encoder readings (default 2)')
    p.add_argument('--pulse-voltage', type=float, default=1.0,
                   help='DAQ output volts of the pulse, at most 3 (default 1.0)')
    p.add_argument('--pulse-time', type=float, default=0.2,
                   help='seconds of the pulse, at most 1 (default 0.2)')
    p.add_argument('--first-contact', action='store_true',
                   help=f'run every first-contact check: {", ".join(FIRST_CONTACT)}')
    p.add_argument('--checks', default='',
                   help='comma-separated first-contact checks to run (of the above)')
    p.add_argument('--loopback-input', default='',
                   help='analog input wired to the motor output, e.g. Dev1/ai1 (output-zero, '
                        'skipped-edges)')
    p.add_argument('--timing-rates', default='100,250,500,1000',
                   help='sample rates of the timing check, Hz (default 100,250,500,1000)')
    p.add_argument('--timing-seconds', type=float, default=120.0,
                   help='seconds of the timing check at each rate (default 120)')
    p.set_defaults(run=run)


def confirm(question: str) -> bool:
    """y/N on standard input; end of input counts as no."""
    print(f'{question} [y/N] ', end='', flush=True)
    answer = sys.stdin.readline()
    if not answer:
        print()
    return answer.strip().lower() in ('y', 'yes')


def selected_checks(args) -> list[str]:
    if args.first_contact:
        return list(FIRST_CONTACT)
    chosen = [c.strip() for c in args.checks.split(',') if c.strip()]
    unknown = [c for c in chosen if c not in FIRST_CONTACT]
    if unknown:
        raise UsageError(f'--checks: unknown {", ".join(unknown)}; known: '
                         f'{", ".join(FIRST_CONTACT)}')
    return chosen


def timing_rates(text: str) -> list[float]:
    try:
        rates = [float(r) for r in text.split(',') if r.strip()]
    except ValueError:
        rates = []
    if not rates or not all(0.0 < r <= 2000.0 for r in rates):
        raise UsageError('--timing-rates must be rates in (0, 2000] Hz, e.g. 100,250; got '
                         f'{text!r}')
    return rates


def run(args) -> int:
    if not 0.0 < args.pulse_voltage <= rig_check.MAX_PULSE_VOLTS:
        raise UsageError(f'--pulse-voltage must be in (0, {rig_check.MAX_PULSE_VOLTS}] V, '
                         f'got {args.pulse_voltage:g}')
    if not 0.0 < args.pulse_time <= rig_check.MAX_PULSE_SECONDS:
        raise UsageError(f'--pulse-time must be in (0, {rig_check.MAX_PULSE_SECONDS}] s, '
                         f'got {args.pulse_time:g}')
    if not args.read_time >= 0.0:
        raise UsageError(f'--read-time must be >= 0 s, got {args.read_time:g}')
    if not args.timing_seconds > 0.0:
        raise UsageError(f'--timing-seconds must be > 0 s, got {args.timing_seconds:g}')
    checks, rates = selected_checks(args), timing_rates(args.timing_rates)
    try:
        with tempfile.TemporaryDirectory(prefix='rip-rig-check-') as scratch:
            return check_rig(args, checks, rates, Path(scratch))
    except DaqDriverMissingError as exc:
        raise RigError(f'{exc}; to try the check without the card: rip rig check --backend sim'
                       ) from None


def check_rig(args, checks: list[str], rates: list[float], scratch: Path) -> int:
    config = DaqConfig(arm_counter=args.arm_counter, pendulum_counter=args.pendulum_counter,
                       motor_output=args.motor_output,
                       arm_pulses_per_rev=args.arm_pulses_per_rev,
                       pendulum_pulses_per_rev=args.pendulum_pulses_per_rev,
                       sample_rate=args.sample_rate, timing='auto',
                       enable_line=args.amplifier_enable_line,
                       loopback_input=args.loopback_input)
    # the sim card's output register outlives a process, as the card's output does; a fresh
    # card's reads 0 V
    sim = {}
    if args.backend == 'sim':
        sim = {'voltage_log': str(scratch / 'volts')}
        zero_voltage_log(sim['voltage_log'])
    arm = EncoderChannel(args.arm_pulses_per_rev, 0.0, args.arm_encoder_direction)
    pendulum = EncoderChannel(args.pendulum_pulses_per_rev, math.pi,
                              args.pendulum_encoder_direction)
    daq = make_daq(args.backend, config, **sim)
    print(f'backend {args.backend}; devices:')
    for line in daq.describe_devices():
        print(f'  {line}')
    results: list[CheckResult] = []
    volts = args.motor_polarity * args.pulse_voltage
    if 'output-zero' in checks:     # before anything of ours opens the card
        results.append(output_zero(args, config, sim.get('voltage_log', ''), volts))
    # asked before the card is open: a hardware-timed card must be read every edge
    do_pulse = confirm_pulse(args, volts)
    guard = OutputGuard(args.backend, config, sim.get('voltage_log', ''))
    guard.start()
    try:
        with daq:
            print(f'channels: arm encoder {config.arm_counter}, pendulum encoder '
                  f'{config.pendulum_counter}, motor output {config.motor_output}: configured')
            print(f'timing: {daq.clock.timing}' + (f' ({daq.timing_note})' if daq.timing_note
                                                   else ''))
            read_live(daq, arm, pendulum, args.read_time)
            pulsed = pulse(daq, arm, pendulum, volts, args.pulse_time) if do_pulse else 0
            if 'revolution' in checks:
                for joint, channel in (('arm', arm), ('pendulum', pendulum)):
                    results.append(revolution(daq, joint, channel))
            if 'skipped-edges' in checks:
                low = rig_check.ZERO_TOLERANCE * 5.0
                results.append(rig_check.skipped_edge_check(daq, -low, low))
    finally:
        guard.stop(safe=daq.left_safe)
    if 'timing' in checks:
        print(f'timing check: {", ".join(f"{r:g}" for r in rates)} Hz, '
              f'{args.timing_seconds:g} s each ...', flush=True)
        results.append(rig_check.timing_check(
            lambda rate: make_daq(args.backend, replace(config, sample_rate=rate), **sim),
            rates, args.timing_seconds))
    for result in results:
        print(f'{result.status.upper():8s}{result.name}: {result.found}'
              + (f'\n        -> {result.advice}' if result.advice else ''))
    failed = any(result.status == 'fail' for result in results)
    return ExitCode.OK if pulsed == ExitCode.OK and not failed else not_met('rig check')


def output_zero(args, config: DaqConfig, voltage_log: str, volts: float) -> CheckResult:
    """Run the output-zero check: ask first (it moves the motor), then hold and kill a driver."""
    if not (args.loopback_input or args.backend == 'sim'):
        return CheckResult('output-zero', 'skipped', 'no loopback input',
                           'wire the motor output to an analog input (e.g. AO 0 to AI 1) and '
                           'pass --loopback-input Dev1/ai1')
    question = (f'output-zero check: a holder process puts {volts:+.2f} V on the motor for '
                f'{args.pulse_time:g} s, twice, and is killed the second time. Apply it?')
    if args.yes:
        print(f'{question} yes (--yes)')
    elif not confirm(question):
        return CheckResult('output-zero', 'skipped', 'declined')

    def read_output() -> float:
        return read_output_loopback(args.backend, config, voltage_log)

    def hold(end: str) -> None:
        command = [sys.executable, '-m', 'rip_driver.output_hold', '--backend', args.backend,
                   '--arm-counter', config.arm_counter, '--pendulum-counter',
                   config.pendulum_counter, '--motor-output', config.motor_output,
                   '--output-range', repr(config.output_range), '--enable-line',
                   config.enable_line, '--voltage-log', voltage_log, '--volts', repr(volts),
                   '--seconds', repr(args.pulse_time), '--end', end]
        try:
            holder = subprocess.run(command, capture_output=True, text=True,
                                    timeout=HOLD_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise RigError(f'the output-zero holder did not end within {HOLD_TIMEOUT_S:g} s: '
                           'switch the amplifier off and check the card') from None
        lines = holder.stdout.splitlines()
        guard = int(lines[0].split()[1]) if lines and lines[0].startswith('guard ') else 0
        deadline = time.monotonic() + HOLD_TIMEOUT_S
        while guard and Path(f'/proc/{guard}').exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        for line in holder.stderr.splitlines():
            if line.startswith('output guard:'):
                print(f'  {line}')
        expected = 0 if end == 'close' else -signal.SIGKILL
        if holder.returncode != expected or f'holding {volts!r}' not in lines:
            error = (holder.stderr.strip().splitlines() or [f'exit code {holder.returncode}'])
            raise RigError(f'the output-zero holder ({end}) did not hold {volts:+.2f} V and '
                           f'end as meant: {error[-1]}')
    return rig_check.output_zero_check(read_output, hold)


def revolution(daq: DaqBackend, joint: str, channel: EncoderChannel) -> CheckResult:
    """Read the joint while it is turned once by hand, between two Enters."""
    seen = 'from above' if joint == 'arm' else 'from the front'
    print(f'revolution ({joint}): mark where the {joint} is and press Enter; turn it one '
          f'revolution counter-clockwise seen {seen}, back to the mark, and press Enter')
    latest: list[int] = []
    stop = threading.Event()
    failure: list[Exception] = []

    def sample() -> None:      # the card is read every cycle while the hand turns the joint
        try:
            while not stop.is_set():
                daq.wait_for_next_sample()
                latest[:] = [daq.read_counts()[0 if joint == 'arm' else 1]]
                daq.write_voltage(0.0)
        except Exception as exc:  # noqa: B902 - reported by the check
            failure.append(exc)
    reader = threading.Thread(target=sample, daemon=True)
    reader.start()
    try:
        marks = []
        for _ in range(2):
            if not sys.stdin.readline():
                return CheckResult(f'revolution ({joint})', 'skipped', 'no answer at the prompt')
            while not latest and not failure:
                time.sleep(0.01)
            marks.append(latest[0] if latest else 0)
    finally:
        stop.set()
        reader.join(timeout=2.0)
    if failure:
        raise failure[0]
    travel = channel.angle(marks[1]) - channel.angle(marks[0])
    return rig_check.revolution_check(joint, travel, channel.pulses_per_rev)


def read_live(daq: DaqBackend, arm: EncoderChannel, pendulum: EncoderChannel,
              seconds: float) -> None:
    if seconds <= 0.0:
        return
    print(f'encoders for {seconds:g} s (turn the arm by hand counter-clockwise seen from above: '
          'q1 must increase):')
    samples = rig_check.read_encoders(daq, arm, pendulum, seconds)
    every = max(1, len(samples) // 8)
    for s in samples[::every]:
        print(f'  t {s.time_s:5.2f} s   q1 {s.arm:+8.4f} rad   q2 {s.pendulum:+8.4f} rad')
    print(f'  range: q1 [{min(s.arm for s in samples):+.4f}, {max(s.arm for s in samples):+.4f}]'
          f' rad, q2 [{min(s.pendulum for s in samples):+.4f}, '
          f'{max(s.pendulum for s in samples):+.4f}] rad')


def confirm_pulse(args, volts: float) -> bool:
    question = (f'motor pulse: {volts:+.2f} V for {args.pulse_time:g} s (positive torque with '
                f'motor_polarity {args.motor_polarity:+d}); the pendulum must hang at rest. '
                'Apply it?')
    if args.yes:
        print(f'{question} yes (--yes)')
        return True
    if confirm(question):
        return True
    print('motor pulse skipped: the signs of the motor and the encoders are not checked')
    return False


def pulse(daq: DaqBackend, arm: EncoderChannel, pendulum: EncoderChannel, volts: float,
          seconds: float) -> int:
    """Give the pulse with the amplifier enabled for it; return its verdict."""
    daq.enable_amplifier(True)
    try:
        response = rig_check.pulse_test(daq, arm, pendulum, volts, seconds)
    finally:
        daq.enable_amplifier(False)
    print(f'  arm moved {response.arm_travel:+.4f} rad (first motion {response.arm_direction:+d}),'
          f' pendulum moved {response.pendulum_travel:+.4f} rad '
          f'(first motion {response.pendulum_direction:+d}); output back at '
          f'{daq.last_voltage:g} V')
    verdict = rig_check.judge(response, rig_check.expected_directions())
    print(f'{"ok" if verdict.ok else "FIX"}: {verdict.message}')
    return ExitCode.OK if verdict.ok else not_met('rig check')
