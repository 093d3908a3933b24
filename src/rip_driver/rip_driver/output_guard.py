# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The output guard: a small process beside the driver that writes 0 V when the driver dies.

The card's analog output keeps its last value when the process that wrote it is gone, and an
M Series AO has no watchdog of its own. Every orderly exit of the driver writes 0 V
(rip_driver.daq.DaqBackend.close); a SIGKILL, a segfault or the out-of-memory killer does
not. So whoever opens the DAQ for the motor (the driver node, `rip rig check`) first starts
a guard, and tells it at the end whether it left the output safe:

    guard = OutputGuard(backend, config)   # python -m rip_driver.output_guard ...
    guard.start()                          # returns once the guard is ready
    try:
        daq.open() ... daq.close()
    finally:
        guard.stop(safe=daq.left_safe)     # 0 V written, enable low: the guard just exits

The guard holds the read end of a pipe whose write end only the driver has. When the driver
process ends, for any reason, the operating system closes its end; the guard reads the end
of the pipe. If the driver said "safe" first (its own close wrote 0 V), the guard exits
quietly. If not, it opens the motor output on its own and writes 0 V - NI-DAQmx frees a dead
process's tasks, so the channel can be opened again - lowers the amplifier enable line if
there is one, and says so on stderr (the driver's log stream):

    output guard: the driver (pid 4711) exited without its safe stop: wrote 0 V to Dev1/ao0

or, when even that fails, why, and to switch the amplifier off. The guard runs in a session of
its own (Ctrl-C or a signal to the driver's process group does not reach it) and ignores
SIGINT. It imports what it needs to write 0 V (nidaqmx for the card) before it says it is
ready, so that it acts at once; `start()` waits for that (a fraction of a second) and
raises OutputGuardError if the guard does not come up - the driver does not run unguarded.

What it cannot cover: a frozen host or a kernel panic (the guard is frozen too), a lost
power supply of the PC (the amplifier still powered), a driver alive but hung. That is the
hardware emergency stop's job, in the amplifier's enable or power path, and on every rig.

For the sim backend the "card" that survives the driver is its voltage log
(rip_driver.sim_daq: `sim_voltage_log`), which the guard rewrites with 0 V.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import select
import signal
import subprocess
import sys
from typing import Callable

from rip_driver.daq import DaqConfig
from rip_driver.errors import OutputGuardError
from rip_msgs.errors import RipError

SAFE = b'safe\n'    # what the driver writes to the pipe once its close() wrote 0 V
READY = b'ready\n'  # what the guard writes on its stdout once it can act
EXIT_TIMEOUT_S = 5.0
READY_TIMEOUT_S = 30.0   # a cold start on a slow machine, imports from a cold disk


class OutputGuard:
    """The driver's side: start the guard, tell it at the end whether the stop was safe."""

    def __init__(self, backend: str, config: DaqConfig, voltage_log: str = '') -> None:
        self.backend, self.config, self.voltage_log = backend, config, voltage_log
        self._process: subprocess.Popen | None = None

    @property
    def pid(self) -> int:
        """Return the pid of the guard process (0 before start)."""
        return self._process.pid if self._process is not None else 0

    def start(self) -> None:
        c = self.config
        command = [sys.executable, '-m', 'rip_driver.output_guard', '--backend', self.backend,
                   '--motor-output', c.motor_output, '--output-range', repr(c.output_range),
                   '--enable-line', c.enable_line, '--voltage-log', self.voltage_log,
                   '--driver-pid', str(os.getpid())]
        process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                   start_new_session=True, close_fds=True)
        ready = select.select([process.stdout], [], [], READY_TIMEOUT_S)[0]
        said = process.stdout.readline() if ready else b''
        process.stdout.close()
        if said != READY:
            try:      # at its end of file the guard has exited, or is about to
                exited = process.wait(EXIT_TIMEOUT_S) if ready else None
            except subprocess.TimeoutExpired:
                exited = None
            process.kill()
            process.wait()
            why = (f'it exited with code {exited}' if exited is not None
                   else f'no answer in {READY_TIMEOUT_S:g} s')
            raise OutputGuardError(f'the output guard did not start ({why}): the DAQ is not '
                                   'opened without it (output_guard:=false runs unguarded)')
        self._process = process

    def stop(self, safe: bool) -> None:
        """
        End the guard: `safe` when the output was left at 0 V by the driver itself.

        Not safe: the guard writes 0 V, as if the driver had died.
        """
        process, self._process = self._process, None
        if process is None:
            return
        try:
            if safe:
                process.stdin.write(SAFE)
            process.stdin.close()
        except OSError:
            pass
        try:
            process.wait(EXIT_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def zeroing(backend: str, config: DaqConfig, voltage_log: str) -> Callable[[], str]:
    """
    Return what writes 0 V on `backend`'s output on its own and says what it did.

    Imported at the guard's start, so that it acts at once; RipDriverError if it failed.
    """
    if backend == 'sim':
        from rip_driver.voltage_log import zero_voltage_log

        def zero_sim() -> str:
            if not voltage_log:
                return 'nothing to do: the simulated card ended with the driver'
            zero_voltage_log(voltage_log)
            return f'wrote 0 V to the sim voltage log {voltage_log}'
        return zero_sim
    from rip_driver.nidaqmx_daq import import_nidaqmx, zero_output
    with contextlib.suppress(RipError):
        import_nidaqmx()     # now, not when it has to act (a missing package: said then)

    def zero_card() -> str:
        zero_output(config)
        enable = f' and lowered the enable line {config.enable_line}' if config.enable_line else ''
        return f'wrote 0 V to {config.motor_output}{enable}'
    return zero_card


def main(argv: list[str] | None = None) -> int:
    """Wait for the driver's pipe to close; write 0 V unless it said safe. 0 done, 2 failed."""
    parser = argparse.ArgumentParser(prog='python -m rip_driver.output_guard',
                                     description='write 0 V when the driver dies (module doc)')
    parser.add_argument('--backend', required=True)
    parser.add_argument('--motor-output', required=True)
    parser.add_argument('--output-range', type=float, required=True)
    parser.add_argument('--enable-line', default='')
    parser.add_argument('--voltage-log', default='')
    parser.add_argument('--driver-pid', type=int, default=0)
    args = parser.parse_args(argv)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    config = DaqConfig(motor_output=args.motor_output, output_range=args.output_range,
                       enable_line=args.enable_line)
    zero = zeroing(args.backend, config, args.voltage_log)
    sys.stdout.buffer.write(READY)
    sys.stdout.flush()
    said = b''
    while chunk := sys.stdin.buffer.read(64):
        said += chunk
    if said.endswith(SAFE):
        return 0
    who = f'the driver (pid {args.driver_pid})'
    try:
        done = zero()
    except RipError as exc:
        print(f'output guard: {who} exited without its safe stop, and 0 V could not be '
              f'written: {exc}; switch the amplifier off', file=sys.stderr, flush=True)
        return 2
    print(f'output guard: {who} exited without its safe stop: {done}', file=sys.stderr,
          flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
