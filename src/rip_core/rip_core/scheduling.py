# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Real-time scheduling, without rclpy (the nodes and the driver's loop).

On Linux a thread asks for SCHED_FIFO at a priority (needs CAP_SYS_NICE or an rtprio limit,
e.g. `@realtime - rtprio 98` in /etc/security/limits.conf) and, always, for a timer slack of
1 ns instead of the default 50 us, so that sleeps end on time. Only the calling thread (and
threads it starts afterwards) is affected.

A process may also hold a CPU latency request (the kernel's PM QoS, /dev/cpu_dma_latency),
which is the whole machine's: while any process holds 0 us, an idle CPU polls instead of
halting, so a thread woken by a timer or a message starts at once and on warm caches.
On a virtual machine a halted virtual CPU comes back to colder caches and slower code, and
the loop takes less CPU with the request held (benchmarks/graph_latency.py measures both
ways; the figures are on the results pages, docs/results/). The price is power, and
on a virtual machine host CPU time that the guest counts as idle, on every CPU for as long
as the request is held. The kernel drops the request when the process ends, however it
ends. The same request real-time test tools such as cyclictest make by default.

What a process of the loop asks for is LoopScheduling: three read-only parameters of every
node of the loop (the simulated plant, reference, controller, identification experiment),
applied by rip_core.runtime before rclpy starts its threads, so that the middleware's threads
inherit them. The RIP_* variables below override them for every process of the loop at once.

realtime_priority is the loop's priority; each process runs at it less the steps of its
stage in the loop (LoopStage). Processes of one SCHED_FIFO priority on one CPU run in turn,
each until it blocks: at one priority a command published by the controller would wait
for the controller's own work after it (its diagnostics, its display copy) and for a
reference point being sent. One step down per stage, the command's arrival preempts both.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import threading
from dataclasses import dataclass, fields, replace
from enum import IntEnum

from rip_core.errors import SchedulingError
from rip_core.params import param, specs

PR_SET_TIMERSLACK = 29  # linux/prctl.h
LOOP_PRIORITY = 50   # realtime_priority by default: the plant's; the others by LoopStage
PRIORITY_ENV = 'RIP_RT_PRIORITY'   # overrides realtime_priority of the loop's processes
CPUS_ENV = 'RIP_CPUS'              # every process's CPUs; overrides cpus of the loop's
LOOP_CPUS_ENV = 'RIP_LOOP_CPUS'    # the loop's processes' CPUs, in place of RIP_CPUS
CPU_LATENCY_ENV = 'RIP_CPU_LATENCY_US'   # overrides cpu_latency_us ('off' = -1)
SCHEDULING_ENVS = (PRIORITY_ENV, CPUS_ENV, LOOP_CPUS_ENV, CPU_LATENCY_ENV)
OVERRIDE_OF = {'realtime_priority': PRIORITY_ENV, 'cpus': LOOP_CPUS_ENV,
               'cpu_latency_us': CPU_LATENCY_ENV}   # LoopScheduling name -> its override
LOOP_CPU_LATENCY_US = 0    # the loop's request by default: idle CPUs poll
NO_LATENCY_REQUEST = -1    # cpu_latency_us of a process that makes no request
CPUS_AUTO = 'auto'         # cpus: the last CPU under SCHED_FIFO, else every CPU allowed
CPUS_ALL = 'all'           # cpus: every CPU allowed
CPU_LATENCY_DEVICE = '/dev/cpu_dma_latency'
_held: list[int] = []      # the open requests: each lasts while its descriptor is open


class LoopStage(IntEnum):
    """
    A process's place in the loop: how many SCHED_FIFO priority steps below realtime_priority.

    SAMPLE  takes each sample and applies its command: the simulated plant, the composed set
    ANSWER  answers each sample with a command: the controller, the identification experiment
    FEED    feeds the answering process between samples: the reference
    """

    SAMPLE = 0
    ANSWER = 1
    FEED = 2

    def priority(self, realtime_priority: int) -> int:
        """Return the SCHED_FIFO priority at this stage (0: the default scheduler; >= 1)."""
        return 0 if realtime_priority <= 0 else max(1, realtime_priority - self)


@dataclass(frozen=True)
class LoopScheduling:
    """
    How a process of the loop is scheduled: read-only parameters, applied once at its start.

    Where the system refuses one (no CAP_SYS_NICE or RLIMIT_RTPRIO, a CPU not allowed, no
    write access to /dev/cpu_dma_latency) the process runs on without it and says so.
    """

    realtime_priority: int = param(
        LOOP_PRIORITY, "the loop's SCHED_FIFO priority, applied at start to every thread of the "
        'process less its stage (plant 0, controller 1, reference 2 steps below; 0: the '
        'default scheduler; env RIP_RT_PRIORITY overrides)', '', 0, 99, read_only=True)
    cpus: str = param(
        CPUS_AUTO, "CPUs of the process, applied at start: 'auto' (the last CPU it may use "
        "when under SCHED_FIFO, else all), 'all', or a list such as '1' or '0,1' (env "
        'RIP_LOOP_CPUS, else RIP_CPUS, overrides)', read_only=True)
    cpu_latency_us: int = param(
        LOOP_CPU_LATENCY_US, 'CPU wake-up latency request held while the process runs (0: '
        'idle CPUs poll instead of halting; -1: no request; env RIP_CPU_LATENCY_US overrides, '
        'off = -1)', 'us', NO_LATENCY_REQUEST, 2**31 - 1, read_only=True)

    def __post_init__(self):
        if not isinstance(self.cpus, str) or cpu_set(self.cpus, {0}) is None:
            raise SchedulingError(f"cpus {self.cpus!r} is not 'auto', 'all' or a list of CPU "
                                  "numbers such as '1' or '0,1'")

    @classmethod
    def of(cls, values: dict) -> LoopScheduling:
        """Return the LoopScheduling of a node's parameter values; SchedulingError if bad."""
        return cls(**{name: values[name] for name in cls.names() if name in values})

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Return the parameter names, in order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def default_scheduler(cls) -> LoopScheduling:
        """Return the settings of a process with no deadline: nothing asked of the system."""
        return cls(0, CPUS_ALL, NO_LATENCY_REQUEST)

    def as_parameters(self) -> dict[str, object]:
        """Return {parameter name: value}."""
        return {name: getattr(self, name) for name in self.names()}


def scheduling_from(values: dict, environ=os.environ) -> tuple[LoopScheduling, list[str]]:
    """
    Return the LoopScheduling of parameter `values` (others default) with the RIP_* overrides.

    A value of the wrong type or out of range is left at its default here (the node refuses
    it when it declares its parameters); a bad override is named in the list returned and
    left out.
    """
    wanted = LoopScheduling()
    for name, value in values.items():
        if name == 'cpus' and isinstance(value, int) and not isinstance(value, bool):
            value = str(value)   # `cpus: 1` in YAML, as the node widens it
        if name in LoopScheduling.names() and _valid(name, value):
            wanted = replace(wanted, **{name: value})
    refused = []
    overrides = [(CPUS_ENV, 'cpus'), *((env, name) for name, env in OVERRIDE_OF.items())]
    for env, name in overrides:   # RIP_LOOP_CPUS after (over) RIP_CPUS
        text = environ.get(env, '').strip()
        if not text:
            continue
        value: object = text
        if name != 'cpus':
            value = (NO_LATENCY_REQUEST if env == CPU_LATENCY_ENV and text.lower() == 'off'
                     else int(text) if text.lstrip('-').isdigit() else None)
        if value is None or not _valid(name, value):
            refused.append(f'{env}={text} is not a value of {name}, not applied')
            continue
        wanted = replace(wanted, **{name: value})
    return wanted, refused


def _valid(name: str, value) -> bool:
    """Say whether `value` is a value parameter `name` of LoopScheduling may take."""
    if name == 'cpus':
        return isinstance(value, str) and cpu_set(value, {0}) is not None
    spec = specs(LoopScheduling)[name]   # the range the node's descriptor enforces
    return (isinstance(value, int) and not isinstance(value, bool)
            and spec.low <= value <= spec.high)


def cpu_set(spec: str, allowed: set[int], fifo: bool = True) -> set[int] | None:
    """
    Return the CPUs `spec` names among `allowed` (auto: the last under SCHED_FIFO, else all).

    A list may name CPUs outside `allowed` (the system refuses them when applied); None when
    `spec` is not a value of `cpus`.
    """
    text = spec.strip().lower()
    if text == CPUS_ALL or (text == CPUS_AUTO and not fifo):
        return set(allowed)
    if text == CPUS_AUTO:
        return {max(allowed)}
    try:
        listed = {int(c) for c in text.split(',')}
    except ValueError:
        return None
    return listed if listed and min(listed) >= 0 else None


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
