"""
Real-time scheduling, without rclpy (the nodes and the driver's loop).

On Linux a thread asks for SCHED_FIFO at a priority (needs CAP_SYS_NICE or an rtprio limit,
e.g. `@realtime - rtprio 98` in /etc/security/limits.conf) and, always, for a timer slack of
1 ns instead of the default 50 us, so that sleeps end on time. Only the calling thread (and
threads it starts afterwards) is affected.

A process may also hold a CPU latency request (the kernel's PM QoS, /dev/cpu_dma_latency),
which is the whole machine's: while any process holds 0 us, an idle CPU polls instead of
halting, so a thread woken by a timer or a message starts at once and on warm caches.
Measured on a 2-core virtual machine (benchmarks/graph_latency.py, the 1 kHz composed set
with the recorder): a halted virtual CPU came back to code running two to three times
slower, and the loop took a third less CPU with the request held. The price is power, and
on a virtual machine host CPU time that the guest counts as idle, on every CPU for as long
as the request is held. The kernel drops the request when the process ends, however it
ends. The same request real-time test tools such as cyclictest make by default.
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
CPU_LATENCY_ENV = 'RIP_CPU_LATENCY_US'   # the loop's processes' CPU latency request [us]
LOOP_CPU_LATENCY_US = 0    # what `rip launch` asks for in real time: idle CPUs poll
CPU_LATENCY_DEVICE = '/dev/cpu_dma_latency'
_held: list[int] = []      # the open requests: each lasts while its descriptor is open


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


def hold_cpu_latency(microseconds: int, device: str = CPU_LATENCY_DEVICE) -> str | None:
    """
    Ask the kernel that no CPU take longer than `microseconds` to wake, for this process's life.

    Returns None when the request is held, else why not (a phrase). The request is the open
    descriptor of `device`, left open on purpose: the kernel drops it at the process's end.
    """
    if not 0 <= microseconds <= 2**31 - 1:
        return f'{microseconds} is not a latency in microseconds (0 to 2147483647)'
    try:
        fd = os.open(device, os.O_WRONLY)
    except OSError as exc:
        return f'{device}: {exc.strerror}'
    try:
        os.write(fd, microseconds.to_bytes(4, sys.byteorder, signed=True))
    except OSError as exc:
        os.close(fd)
        return f'{device}: {exc.strerror}'
    _held.append(fd)
    return None


def holds_cpu_latency(pid: int | str = 'self', device: str = CPU_LATENCY_DEVICE) -> bool:
    """Say whether process `pid` holds a CPU latency request (has `device` open); False if gone."""
    fds = f'/proc/{pid}/fd'
    try:
        listed = os.listdir(fds)
    except FileNotFoundError:   # the process has ended
        return False
    for fd in listed:
        try:
            if os.readlink(f'{fds}/{fd}') == device:
                return True
        except FileNotFoundError:   # closed meanwhile
            pass
    return False


def cpu_latency_refused(device: str = CPU_LATENCY_DEVICE) -> str | None:
    """Return why a CPU latency request would be refused to this process, None if granted."""
    try:
        fd = os.open(device, os.O_WRONLY)   # a request of no constraint until it is closed
    except OSError as exc:
        return f'{device}: {exc.strerror}'
    os.close(fd)
    return None
