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
"""

from __future__ import annotations

import os
from pathlib import Path

PROFILE = Path(__file__).with_name('fastdds_loopback.xml')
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
            and all(env.get(v, str(PROFILE)) == str(PROFILE) for v in PROFILE_VARIABLES))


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
    os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(PROFILE)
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
