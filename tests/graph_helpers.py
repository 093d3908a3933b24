# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""Helpers shared by the node-graph tests (tests/test_graph_*.py)."""

from __future__ import annotations

import bisect
import math
import os
import re
import subprocess
import sys

from node_processes import ros_env

from rip_core import transport
from rip_msgs.convert import (joint_state_from_cdr, joint_state_to_tuple, reference_time_ns,
                              reference_to_tuple)

RIP = [sys.executable, '-m', 'rip_bringup.cli']
# A deep probe queue: the probe's Python executor may lag the 1-2 kHz topics for a moment.
DEEP = 5000


def rip(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([*RIP, *args], capture_output=True, text=True, timeout=timeout,
                          env=ros_env())


def record_experiment(node_set: str, bag, *args: str) -> None:
    """`rip launch NODE_SET --experiment ident --record BAG ARGS...`, which must end well."""
    run = rip('launch', node_set, '--experiment', 'ident', '--record', str(bag), *args,
              timeout=400)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert 'experiment exited with code 0' in run.stdout


def launched_pids(launch_stdout: str) -> dict[str, int]:
    """{node: pid} from the `[launch] started NODE (pid N)` lines."""
    return {m.group(1): int(m.group(2))
            for m in re.finditer(r'\[launch\] started (\w+) \(pid (\d+)\)', launch_stdout)}


def alive(pid: int) -> bool:
    """True while the process exists and is not a zombie."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except FileNotFoundError:
        return False


def states(records) -> list[tuple[float, int, tuple, float]]:
    """(receive time, stamp ns, (q1, q2, dq1, dq2), effort) of recorded joint_states."""
    out = []
    for t, msg in records:
        stamp, x, effort = (joint_state_from_cdr(msg) if isinstance(msg, bytes)
                            else joint_state_to_tuple(msg))
        out.append((t, stamp, x, effort))
    return out


def stamp_offset(samples) -> float:
    """The plant's clock on the probe's [s]: the smallest receive-minus-stamp time of
    `states` samples. It is the difference of the two clocks (the probe's monotonic one and
    the plant's: simulated time, or the driver's system clock) plus the quickest delivery,
    which is well under a millisecond here."""
    return min(t - stamp / 1e9 for t, stamp, _, _ in samples)


def arm_errors(window, samples, reference_records) -> list[float]:
    """q_d - q1 of each `states` sample of `window`, with the q_d in force at the sample's own
    stamp. The reference counts t from its node's start, so its clock too is put on the
    probe's by its smallest receive-minus-own time; `samples` (a superset of `window`) gives
    the plant's."""
    refs = sorted((reference_time_ns(m) / 1e9, reference_to_tuple(m)[0], t)
                  for t, m in reference_records)
    shift = stamp_offset(samples) - min(t - own for own, _, t in refs)
    times = [own for own, _, _ in refs]
    errors = []
    for _, stamp, x, _ in window:
        i = bisect.bisect_right(times, stamp / 1e9 + shift) - 1
        assert i >= 0, 'a sample before the first reference point'
        errors.append(refs[i][1] - x[0])
    return errors


def wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


def transitions(log: str) -> list[str]:
    """The controller's mode transition lines (`A -> B at t = ...: reason`) of a launch log."""
    return re.findall(r'\[rip\.controller\]: (\w+ -> \w+ at t = .*)', log)


def no_traceback(*texts: str) -> bool:
    return not any('Traceback' in t for t in texts)


def kill_group(pid: int) -> None:
    try:
        os.killpg(pid, 9)
    except (ProcessLookupError, PermissionError):
        pass


class ParameterServices:
    """Raw rcl_interfaces SetParameters / GetParameters calls from a private context."""

    def __init__(self, timeout: float = 5.0) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.timeout = timeout
        self.context = rclpy.Context()
        transport.init(context=self.context)
        self.node = rclpy.create_node(f'param_caller_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._clients = {}

    def _call(self, srv_type, service: str, request):
        client = self._clients.get(service)
        if client is None:
            client = self._clients[service] = self.node.create_client(srv_type, service)
        assert client.wait_for_service(timeout_sec=self.timeout), f'{service} not available'
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=self.timeout)
        assert future.done(), f'{service} did not answer'
        return future.result()

    def set(self, node: str, name: str, value):
        """The SetParametersResult of setting one parameter (value typed as given)."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter
        request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        return self._call(SetParameters, f'{node}/set_parameters', request).results[0]

    def set_atomically(self, node: str, **values):
        """The SetParametersResult of setting `values` in one atomic call."""
        from rcl_interfaces.srv import SetParametersAtomically
        from rclpy.parameter import Parameter
        request = SetParametersAtomically.Request(
            parameters=[Parameter(n, value=v).to_parameter_msg() for n, v in values.items()])
        return self._call(SetParametersAtomically, f'{node}/set_parameters_atomically',
                          request).result

    def get(self, node: str, name: str):
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python
        answer = self._call(GetParameters, f'{node}/get_parameters',
                            GetParameters.Request(names=[name]))
        return parameter_value_to_python(answer.values[0])

    def call_trigger(self, service: str):
        from std_srvs.srv import Trigger
        return self._call(Trigger, service, Trigger.Request())

    def close(self) -> None:
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
