# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A set of child processes run together: prefixed log streaming and an escalating stop.

Each child runs in its own session (process group), so a Ctrl-C in the terminal reaches
only the parent, which then stops the children in a defined way: SIGINT to every group,
SIGTERM to those still running after STOP_STAGES' timeout, SIGKILL after the next one. A
further Ctrl-C / SIGTERM to the parent while stopping moves on to the next stage at once.
Each child also asks the kernel (prctl PR_SET_PDEATHSIG) for SIGTERM when the parent dies,
so even a SIGKILL of the parent leaves no orphaned node (their own SIGTERM handling zeroes
the torque and finishes a bag).
No rclpy here.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass

PR_SET_PDEATHSIG = 1   # prctl(2): the signal a child gets when its parent dies
DEATH_SIGNAL = signal.SIGTERM   # the nodes' clean stop (zero torque, bag finished)


def _die_with_parent(parent: int):
    """
    Return a preexec_fn.

    The child gets DEATH_SIGNAL when the launcher dies, SIGKILL included (Linux; elsewhere a
    no-op), and exits at once if the launcher is already gone.
    """
    def arm() -> None:
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, int(DEATH_SIGNAL), 0, 0, 0)
        except (OSError, AttributeError):
            return
        if os.getppid() != parent:
            os._exit(1)
    return arm


# (signal, seconds to wait for the processes to exit after it)
STOP_STAGES = ((signal.SIGINT, 5.0), (signal.SIGTERM, 3.0), (signal.SIGKILL, 2.0))
POLL_S = 0.05

_print_lock = threading.Lock()


def _pump(stream, out, prefix: str) -> None:
    for line in stream:
        with _print_lock:
            out.write(prefix + line if line.endswith('\n') else prefix + line + '\n')
            out.flush()
    stream.close()


@dataclass
class Child:
    name: str
    proc: subprocess.Popen
    threads: tuple[threading.Thread, ...]
    last_signal: int | None = None

    def running(self) -> bool:
        return self.proc.poll() is None

    def send(self, sig: int) -> None:
        self.last_signal = sig
        try:
            os.killpg(self.proc.pid, sig)
        except ProcessLookupError:
            pass


class ProcessSet:
    """Children started from (name, argv) pairs with one environment."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = env
        self.children: list[Child] = []

    def start(self, name: str, argv: list[str]) -> Child:
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                stdin=subprocess.DEVNULL, env=self.env, text=True, bufsize=1,
                                start_new_session=True, preexec_fn=_die_with_parent(os.getpid()))
        prefix = f'[{name}] '
        threads = tuple(threading.Thread(target=_pump, args=(stream, out, prefix), daemon=True)
                        for stream, out in ((proc.stdout, sys.stdout), (proc.stderr, sys.stderr)))
        for t in threads:
            t.start()
        child = Child(name, proc, threads)
        self.children.append(child)
        return child

    def first_exited(self) -> Child | None:
        return next((c for c in self.children if not c.running()), None)

    def stop(self, interrupts: list) -> list[Child]:
        """
        Stop every child; returns those that needed SIGKILL.

        `interrupts` is the parent's list of received stop signals: one arriving now skips to
        the next stage.
        """
        killed = []
        for sig, timeout in STOP_STAGES:
            running = [c for c in self.children if c.running()]
            if not running:
                break
            if sig == signal.SIGKILL:
                killed = running
            for c in running:
                c.send(sig)
            seen = len(interrupts)
            deadline = time.monotonic() + timeout
            while (time.monotonic() < deadline and len(interrupts) == seen
                   and any(c.running() for c in running)):
                time.sleep(POLL_S)
        for c in self.children:
            c.proc.wait()
            for t in c.threads:
                t.join(1.0)
        return killed
