# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Whether a node set is already running on this ROS domain.

Two sets on one domain cross-talk: each controller sees both plants, `rip param set`
reaches one of two same-named nodes. A launch checks twice, after its inputs:

DomainLock  an exclusive lock (flock) on a file named for the network namespace and the
            domain, held for the launch's lifetime and released by the kernel when it dies
            (SIGKILL too). A second `rip launch` on the same machine and domain is refused at
            once, whatever the load, with the first one's set, pid and nodes (the file's
            content). With LOCALHOST discovery, (network namespace, domain) is exactly the
            scope DDS traffic reaches.
GraphProbe  a private rclpy context reads the graph for DISCOVERY_S: nodes with the set's
            names started any other way (ros2 run, another host with SUBNET discovery).
            Best effort: discovery over LOCALHOST takes well under a second on a quiet
            machine, seconds on an overloaded one.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
import time
from pathlib import Path

from rip_bringup.errors import RipToolError

DISCOVERY_S = 1.0   # how long the graph is read after joining the domain
SETTLE_S = 0.3      # after the first taken name is seen, how long to collect the others
POLL_S = 0.05


class GraphProbe:
    """A private rclpy context and node that only reads the graph."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.signals import SignalHandlerOptions

        from rip_core import transport

        self._rclpy = rclpy
        self._joined = time.monotonic()
        self.context = rclpy.Context()
        transport.init(context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(f'rip_launch_check_{os.getpid()}', context=self.context,
                                      start_parameter_services=False, enable_rosout=False)

    def taken(self, wanted: list[str]) -> list[str]:
        """Return the full names of `wanted` (e.g. /rip/plant) that running nodes already have."""
        deadline = self._joined + DISCOVERY_S
        found: list[str] = []
        while True:
            seen = {f'{ns.rstrip("/")}/{n}'
                    for n, ns in self.node.get_node_names_and_namespaces()}
            if not found and any(w in seen for w in wanted):
                deadline = min(deadline, time.monotonic() + SETTLE_S)
            found = sorted(w for w in wanted if w in seen)
            if time.monotonic() >= deadline:
                return found
            time.sleep(POLL_S)

    def close(self) -> None:
        self.node.destroy_node()
        self._rclpy.try_shutdown(context=self.context)


class DomainInUseError(RipToolError):
    """Another launch holds the domain's lock; str() says which."""


def _netns() -> str:
    try:
        return os.readlink('/proc/self/ns/net').replace(':', '').strip('[]').replace('[', '-')
    except OSError:
        return 'host'


class DomainLock:
    """The launch's claim on (network namespace, ROS domain); see the module doc."""

    def __init__(self, domain: str, description: str) -> None:
        self.path = Path(tempfile.gettempdir()) / f'rip-launch-{_netns()}-domain{domain}.lock'
        self._fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)   # not inherited
        try:
            fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(self._fd, 4096).decode(errors='replace').strip()
            os.close(self._fd)
            raise DomainInUseError(holder or 'another rip launch') from None
        os.ftruncate(self._fd, 0)
        os.write(self._fd, description.encode())

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
