# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Helpers for graph tests: node processes started like a user starts them, and a probe node.

Nodes under test always run in their own processes; the probe is an rclpy node of the test
process with its own context, spinning in a background thread. Every process gets LOCALHOST
discovery and the run's ROS_DOMAIN_ID (scripts/test sets one per run).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor

from rip_core import transport


def ros_env(**extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_DOMAIN_ID', str(60 + os.getpid() % 40))
    env['PYTHONUNBUFFERED'] = '1'
    env.update(extra)
    return env


class NodeProcess:
    """A child process (a node or a `rip` command) in its own session, output kept in files."""

    def __init__(self, args: list[str], log_dir: Path, name: str, env: dict | None = None) -> None:
        self.name = name
        self.stdout_path = Path(log_dir) / f'{name}.out'
        self.stderr_path = Path(log_dir) / f'{name}.err'
        self._out = open(self.stdout_path, 'w')
        self._err = open(self.stderr_path, 'w')
        self.proc = subprocess.Popen(args, stdout=self._out, stderr=self._err,
                                     env=env or ros_env(), start_new_session=True)

    @classmethod
    def python_module(cls, module: str, *args: str, log_dir: Path, name: str, **kw) -> 'NodeProcess':
        return cls([sys.executable, '-m', module, *args], log_dir, name, **kw)

    def send(self, sig: int) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)

    def wait(self, timeout: float = 15.0) -> int:
        try:
            return self.proc.wait(timeout)
        finally:
            self._out.flush()
            self._err.flush()

    def stop(self) -> None:
        """Best-effort cleanup: SIGINT, then SIGKILL of the whole process group."""
        if self.proc.poll() is None:
            self.send(signal.SIGINT)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        self.proc.wait(5)
        self._out.close()
        self._err.close()

    @property
    def stdout(self) -> str:
        self._out.flush()
        return self.stdout_path.read_text()

    @property
    def stderr(self) -> str:
        self._err.flush()
        return self.stderr_path.read_text()


class Probe:
    """An rclpy node in the test process that records and publishes topics."""

    def __init__(self, name: str = 'probe', executor=SingleThreadedExecutor) -> None:
        self.context = rclpy.Context()
        transport.init(context=self.context)
        self.node = rclpy.create_node(f'{name}_{os.getpid()}', namespace='/rip',
                                      context=self.context)
        self.executor = executor(context=self.context)
        self.executor.add_node(self.node)
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def subscribe(self, msg_type, topic: str, qos=10, raw: bool = False) -> list:
        """A list that fills with (monotonic receive time, message; its bytes if raw)."""
        received: list = []

        def on_msg(msg):
            with self._lock:
                received.append((time.monotonic(), msg))
        with self._lock:
            self.node.create_subscription(msg_type, topic, on_msg, qos, raw=raw)
        return received

    def publisher(self, msg_type, topic: str, qos=10):
        with self._lock:
            return self.node.create_publisher(msg_type, topic, qos)

    def snapshot(self, received: list) -> list:
        with self._lock:
            return list(received)

    def close(self) -> None:
        self._running = False
        self._thread.join(2)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def wait_until(predicate, timeout: float, interval: float = 0.02) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())
