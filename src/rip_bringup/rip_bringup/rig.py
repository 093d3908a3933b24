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

Start with the pendulum hanging at rest and the arm away from its end stops. The direction
options take the values you intend to give the driver (arm_encoder_direction,
pendulum_encoder_direction, motor_polarity), so a flip can be confirmed before it goes into
the driver's parameters. Exit code 0 when every check passed (or the pulse was declined),
1 when a sign must be flipped or a joint did not move, 2 on an error (e.g. no NI-DAQmx).
"""

from __future__ import annotations

import argparse
import math
import sys

from rip_bringup.errors import RipToolError, UsageError
from rip_bringup.exit_codes import ExitCode, not_met
from rip_driver import rig_check
from rip_driver.backends import BACKENDS, make_daq
from rip_driver.daq import DaqBackend, DaqConfig
from rip_driver.encoders import EncoderChannel
from rip_driver.errors import DaqDriverMissingError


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
    p.set_defaults(run=run)


def confirm(question: str) -> bool:
    """y/N on standard input; end of input counts as no."""
    print(f'{question} [y/N] ', end='', flush=True)
    answer = sys.stdin.readline()
    if not answer:
        print()
    return answer.strip().lower() in ('y', 'yes')


def run(args) -> int:
    if not 0.0 < args.pulse_voltage <= rig_check.MAX_PULSE_VOLTS:
        raise UsageError(f'--pulse-voltage must be in (0, {rig_check.MAX_PULSE_VOLTS}] V, '
                         f'got {args.pulse_voltage:g}')
    if not 0.0 < args.pulse_time <= rig_check.MAX_PULSE_SECONDS:
        raise UsageError(f'--pulse-time must be in (0, {rig_check.MAX_PULSE_SECONDS}] s, '
                         f'got {args.pulse_time:g}')
    if not args.read_time >= 0.0:
        raise UsageError(f'--read-time must be >= 0 s, got {args.read_time:g}')
    try:
        config = DaqConfig(arm_counter=args.arm_counter, pendulum_counter=args.pendulum_counter,
                           motor_output=args.motor_output,
                           arm_pulses_per_rev=args.arm_pulses_per_rev,
                           pendulum_pulses_per_rev=args.pendulum_pulses_per_rev,
                           sample_rate=args.sample_rate)
        arm = EncoderChannel(args.arm_pulses_per_rev, 0.0, args.arm_encoder_direction)
        pendulum = EncoderChannel(args.pendulum_pulses_per_rev, math.pi,
                                  args.pendulum_encoder_direction)
        daq = make_daq(args.backend, config)
        devices = daq.describe_devices()
        print(f'backend {args.backend}; devices:')
        for line in devices:
            print(f'  {line}')
        with daq:
            print(f'channels: arm encoder {config.arm_counter}, pendulum encoder '
                  f'{config.pendulum_counter}, motor output {config.motor_output}: configured')
            print(f'timing: {daq.clock.timing}' + (f' ({daq.timing_note})' if daq.timing_note
                                                   else ''))
            read_live(daq, arm, pendulum, args.read_time)
            return pulse(daq, arm, pendulum, args)
    except DaqDriverMissingError as exc:
        raise RigError(f'{exc}; to try the check without the card: rip rig check --backend sim'
                       ) from None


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


def pulse(daq: DaqBackend, arm: EncoderChannel, pendulum: EncoderChannel, args) -> int:
    volts = args.motor_polarity * args.pulse_voltage
    question = (f'motor pulse: {volts:+.2f} V for {args.pulse_time:g} s (positive torque with '
                f'motor_polarity {args.motor_polarity:+d}); the pendulum must hang at rest. '
                'Apply it?')
    if args.yes:
        print(f'{question} yes (--yes)')
    elif not confirm(question):
        print('motor pulse skipped: the signs of the motor and the encoders are not checked')
        return 0
    response = rig_check.pulse_test(daq, arm, pendulum, volts, args.pulse_time)
    print(f'  arm moved {response.arm_travel:+.4f} rad (first motion {response.arm_direction:+d}),'
          f' pendulum moved {response.pendulum_travel:+.4f} rad '
          f'(first motion {response.pendulum_direction:+d}); output back at '
          f'{daq.last_voltage:g} V')
    verdict = rig_check.judge(response, rig_check.expected_directions())
    print(f'{"ok" if verdict.ok else "FIX"}: {verdict.message}')
    return ExitCode.OK if verdict.ok else not_met('rig check')
