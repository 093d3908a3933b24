"""
Scheduling of the driver's cycle thread: real-time priority where the OS grants it.

On Linux the cycle thread asks for SCHED_FIFO at the given priority (needs CAP_SYS_NICE or an
rtprio limit, e.g. `@realtime - rtprio 98` in /etc/security/limits.conf) and, always, for a
timer slack of 1 ns instead of the default 50 us, so that sleeps end on time. Without the
priority the loop still runs, with more period jitter under load (benchmarks/driver_timing.py).
Only the calling thread is affected.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

PR_SET_TIMERSLACK = 29  # linux/prctl.h


def make_current_thread_realtime(priority: int) -> str:
    """
    Request SCHED_FIFO `priority` (1..99; 0 = keep the normal scheduler) for this thread.

    Returns '' when everything asked for was granted, else a one-line reason for a warning.
    """
    if not sys.platform.startswith('linux'):
        return f'real-time scheduling is only implemented on Linux, not on {sys.platform}'
    libc = ctypes.CDLL(ctypes.util.find_library('c'), use_errno=True)
    libc.prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0)
    if priority <= 0:
        return ''
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except OSError as exc:
        return (f'SCHED_FIFO priority {priority} not granted ({exc.strerror}); running with the '
                'normal scheduler, expect more period jitter (set realtime_priority:=0 to '
                'silence this)')
    return ''
