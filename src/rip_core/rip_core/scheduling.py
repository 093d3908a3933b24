"""
Real-time scheduling of the calling thread, without rclpy (the nodes and the driver's loop).

On Linux a thread asks for SCHED_FIFO at a priority (needs CAP_SYS_NICE or an rtprio limit,
e.g. `@realtime - rtprio 98` in /etc/security/limits.conf) and, always, for a timer slack of
1 ns instead of the default 50 us, so that sleeps end on time. Only the calling thread (and
threads it starts afterwards) is affected.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import threading

PR_SET_TIMERSLACK = 29  # linux/prctl.h
LOOP_PRIORITY = 50   # SCHED_FIFO priority of the real-time loop's processes by default
PRIORITY_ENV = 'RIP_RT_PRIORITY'   # the loop's processes' priority (rip_core.runtime)
CPUS_ENV = 'RIP_CPUS'              # every process's CPUs (rip_core.runtime)
LOOP_CPUS_ENV = 'RIP_LOOP_CPUS'    # the loop's processes' CPUs, in place of RIP_CPUS


def request_fifo(priority: int) -> str | None:
    """
    Set a 1 ns timer slack and, for priority 1..99, SCHED_FIFO on this thread.

    Returns None when everything asked for was granted, else why not (a phrase).
    """
    if not sys.platform.startswith('linux'):
        return f'real-time scheduling is only implemented on Linux, not on {sys.platform}'
    libc = ctypes.CDLL(ctypes.util.find_library('c'), use_errno=True)
    libc.prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0)
    if priority <= 0:
        return None
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, OverflowError) as exc:
        return getattr(exc, 'strerror', None) or str(exc)
    return None


def fifo_refused(priority: int) -> str | None:
    """
    Return why SCHED_FIFO at `priority` would be refused to this process, None if granted.

    Asked by request_fifo in a thread of its own that ends at once: on Linux scheduling
    belongs to the calling thread, so the caller's own stays as it is.
    """
    result = ['refused']

    def attempt() -> None:
        result[0] = request_fifo(priority)

    thread = threading.Thread(target=attempt, name='fifo-check')
    thread.start()
    thread.join()
    return result[0]
