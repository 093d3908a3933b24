# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A stand-in driver for `rip rig check`'s output-zero check: hold a voltage, then end.

    python -m rip_driver.output_hold --backend B --volts V --seconds S --end close|kill ...

Opens the DAQ (the rig's channels, software timing: only the output matters) beside an
output guard as the driver node does, raises the amplifier enable line if there is one,
writes V, holds it for S seconds, and then either closes orderly (0 V written, the guard
told) or SIGKILLs itself with V still on the output, as a crash would. It prints the
guard's pid first, so the caller can wait for the guard to be gone too, then `holding V`.
An error is one line on stderr, exit code 2.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time

from rip_driver.backends import BACKENDS, make_daq
from rip_driver.daq import DaqConfig
from rip_driver.output_guard import OutputGuard
from rip_msgs.errors import RipError

ENDS = ('close', 'kill')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='python -m rip_driver.output_hold',
                                     description='hold a voltage, then close or die')
    parser.add_argument('--backend', choices=BACKENDS, required=True)
    parser.add_argument('--arm-counter', default=DaqConfig.arm_counter)
    parser.add_argument('--pendulum-counter', default=DaqConfig.pendulum_counter)
    parser.add_argument('--motor-output', default=DaqConfig.motor_output)
    parser.add_argument('--output-range', type=float, default=DaqConfig.output_range)
    parser.add_argument('--enable-line', default='')
    parser.add_argument('--voltage-log', default='')
    parser.add_argument('--volts', type=float, required=True)
    parser.add_argument('--seconds', type=float, required=True)
    parser.add_argument('--end', choices=ENDS, required=True)
    args = parser.parse_args(argv)
    try:
        config = DaqConfig(arm_counter=args.arm_counter, pendulum_counter=args.pendulum_counter,
                           motor_output=args.motor_output, output_range=args.output_range,
                           enable_line=args.enable_line, timing='software')
        options = {'voltage_log': args.voltage_log} if args.backend == 'sim' else {}
        guard = OutputGuard(args.backend, config, args.voltage_log)
        guard.start()
        print(f'guard {guard.pid}', flush=True)
        daq = make_daq(args.backend, config, **options)
        try:
            daq.open()
            daq.enable_amplifier(True)
            daq.write_voltage(args.volts)
            print(f'holding {args.volts!r}', flush=True)
            time.sleep(args.seconds)
            if args.end == 'kill':
                os.kill(os.getpid(), signal.SIGKILL)
            daq.close()
        finally:
            guard.stop(safe=daq.left_safe)
    except RipError as exc:
        print(f'output hold: {exc}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
