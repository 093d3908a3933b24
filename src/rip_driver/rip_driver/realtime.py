# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Scheduling of the driver's cycle thread: real-time priority where the OS grants it.

The request is rip_core.scheduling's (SCHED_FIFO at the given priority, a 1 ns timer slack);
this module words the warning for the driver. Without the priority the loop still runs, with
more period jitter under load (benchmarks/driver_timing.py).
"""

from __future__ import annotations

from rip_core.scheduling import request_fifo


def make_current_thread_realtime(priority: int) -> str:
    """
    Request SCHED_FIFO `priority` (1..99; 0 = keep the normal scheduler) for this thread.

    Returns '' when everything asked for was granted, else a one-line reason for a warning.
    """
    reason = request_fifo(priority)
    if reason is None:
        return ''
    if priority <= 0:
        return reason
    return (f'SCHED_FIFO priority {priority} not granted ({reason}); running with the '
            'normal scheduler, expect more period jitter (set realtime_priority:=0 to '
            'silence this)')
