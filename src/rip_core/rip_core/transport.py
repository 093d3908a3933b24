# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The DDS transport of every process of the stack: UDPv4 on the loopback interface only.

With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps gives every participant Fast
DDS's shared-memory transport beside UDP, whatever a profile says, and binds its UDP
sockets to every interface. In shared memory a process SIGKILLed while it writes into a
peer's port leaves that port locked to the survivors: a killed reference froze the plant's
publish for Fast DDS's 1 s port health check, a killed plant made another node crash
(SIGSEGV) in its own teardown, and two graphs on one domain id in two network namespaces
(two test runs) share their ports, because the ports are named by domain and participant
only. Over loopback UDP a dead peer leaves nothing behind in the survivors' memory.

`init()` is rclpy.init for the stack's processes (nodes, `rip`, the benchmarks' and tests'
probes). When the environment asks for LOCALHOST discovery with Fast DDS and names no Fast
DDS profile file of its own, it points FASTRTPS_DEFAULT_PROFILES_FILE at
fastdds_loopback.xml (one UDPv4 transport bound to 127.0.0.1, discovery by unicast to
127.0.0.1, no shared memory) and lets rcl read the discovery range as SYSTEM_DEFAULT for
the duration of rclpy.init only, so that rmw_fastrtps takes the profile as it is; the
environment keeps LOCALHOST, and the processes this one starts inherit it (and the profile
file, which Fast DDS reads when the first node makes the participant). The traffic stays
on the loopback interface, more strictly than with LOCALHOST itself. Any other range, RMW
or profile file is left alone; RIP_TRANSPORT=shm keeps rmw_fastrtps's own LOCALHOST set-up
(shared memory and UDP), to compare.

The participant's housekeeping threads (timed events: heartbeats, announcements,
retransmissions; the sender of asynchronous writers) run under the default scheduler. In a
process under SCHED_FIFO (one of the loop's) they run at SCHED_FIFO 1 instead, from a copy
of the profile that says so (realtime_profile, written once into ~/.cache/rip/fastdds): a
housekeeping thread holds a writer's lock while it sends a heartbeat, and the loop's thread
that publishes next waits for that lock. Under the default scheduler any other job on the
CPU could preempt the lock's holder for a whole time slice, milliseconds, while the loop
waited (a priority inversion); at SCHED_FIFO 1 nothing outside the loop preempts it, and it
runs below every thread of the loop as long as realtime_priority is 4 or more (the reference,
two steps down, then at 2 or more). Where no folder is writable the process keeps the plain
profile.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

PROFILE = Path(__file__).with_name('fastdds_loopback.xml')
HOUSEKEEPING_THREADS = ('timed_events_thread', 'builtin_controllers_sender_thread')
HOUSEKEEPING_FIFO_PRIORITY = 1   # the lowest SCHED_FIFO priority: above all but the loop
_DEFAULT_SCHEDULER = '<scheduling_policy>0</scheduling_policy>'
_FIFO = (f'<scheduling_policy>{os.SCHED_FIFO}</scheduling_policy>\n'
         f'          <priority>{HOUSEKEEPING_FIFO_PRIORITY}</priority>')
_REALTIME_PREFIX = 'fastdds_loopback_fifo-'   # the realtime copies' file names
TRANSPORTS = ('udp', 'shm')
RANGE_VARIABLE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')
FASTDDS_RMW = ('', 'rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')


def loopback_profile_applies(env=os.environ) -> bool:
    """Say whether `env` asks for what the loopback profile gives: LOCALHOST over Fast DDS."""
    kind = env.get('RIP_TRANSPORT', 'udp')
    if kind not in TRANSPORTS:
        raise SystemExit(
            f'RIP_TRANSPORT must be one of {", ".join(TRANSPORTS)}, got {kind!r}')
    return (kind == 'udp' and PROFILE.is_file()
            and env.get(RANGE_VARIABLE) == 'LOCALHOST'
            and env.get('RMW_IMPLEMENTATION', '') in FASTDDS_RMW
            and all(_ours(env.get(v, str(PROFILE))) for v in PROFILE_VARIABLES))


def _ours(path: str) -> bool:
    """Say whether `path` is the loopback profile or a realtime copy of it."""
    return path == str(PROFILE) or Path(path).name.startswith(_REALTIME_PREFIX)


def realtime_profile_text() -> str:
    """Return the loopback profile with its housekeeping threads at SCHED_FIFO 1."""
    text = PROFILE.read_text()
    for thread in HOUSEKEEPING_THREADS:
        head, sep, rest = text.partition(f'<{thread}>')
        body, end, tail = rest.partition(f'</{thread}>')
        if not (sep and end and _DEFAULT_SCHEDULER in body):
            raise RuntimeError(f'{PROFILE} has no <{thread}> on the default scheduler')
        text = head + sep + body.replace(_DEFAULT_SCHEDULER, _FIFO) + end + tail
    return text


def realtime_profile() -> Path | None:
    """
    Return the file of realtime_profile_text(), written once per content; None if it cannot be.

    In ~/.cache/rip/fastdds (XDG_CACHE_HOME), else the temporary directory; through a file of
    its own in the same folder and an atomic rename, so that processes starting together each
    read a whole file.
    """
    text = realtime_profile_text()
    name = f'{_REALTIME_PREFIX}{hashlib.sha256(text.encode()).hexdigest()[:16]}.xml'
    folders = []
    try:
        folders.append(Path(os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache')
                       / 'rip' / 'fastdds')
    except RuntimeError:   # no home directory
        pass
    folders.append(Path(tempfile.gettempdir()))
    for folder in folders:
        path = folder / name
        try:
            if path.is_file() and path.read_text() == text:
                return path
            folder.mkdir(parents=True, exist_ok=True)
            fd, scratch = tempfile.mkstemp(dir=folder, prefix=f'.{name}.')
            with os.fdopen(fd, 'w') as f:
                f.write(text)
            os.replace(scratch, path)
            return path
        except OSError:
            continue
    return None


def init(**kwargs) -> None:
    """
    Initialize rclpy with the stack's transport (see the module's docstring).

    The keyword arguments are rclpy.init's. The discovery range rcl reads is SYSTEM_DEFAULT
    during the call only; os.environ keeps LOCALHOST, also when rclpy.init raises.
    """
    import rclpy
    if not loopback_profile_applies():
        rclpy.init(**kwargs)
        return
    realtime = os.sched_getscheduler(0) in (os.SCHED_FIFO, os.SCHED_RR)
    profile = (realtime_profile() if realtime else None) or PROFILE   # nowhere to write: plain
    os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(profile)
    os.environ[RANGE_VARIABLE] = 'SYSTEM_DEFAULT'
    try:
        rclpy.init(**kwargs)
    finally:
        os.environ[RANGE_VARIABLE] = 'LOCALHOST'


def describe(env=os.environ) -> str:
    """Say what discovery and transport `env` gives a participant, for a log line."""
    if loopback_profile_applies(env):
        return 'LOCALHOST, loopback UDPv4 only (rip_core.transport)'
    return env.get(RANGE_VARIABLE, 'unset')
