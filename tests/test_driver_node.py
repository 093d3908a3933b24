# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The driver node in its own process on the sim backend: watchdog, soft limit, exit paths,
parameter validation, and the missing NI-DAQmx driver.

Applied torque is read from the effort of joint_states, the voltage the "card" was left at
from the sim backend's voltage log. Times across processes use the joint_states stamps
(system clock) against time.time_ns() here. The effort of a sample is the torque applied
over the period that ended at it, so the output went to zero one period before the stamp of
the first zero-effort sample.
"""

import math
import re
import signal
import sys
import time

import pytest
from graph_helpers import DEEP, states
from node_processes import NodeProcess, Probe, wait_until
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String
from std_srvs.srv import Trigger

from rip_msgs import names, qos

RATE = 100.0
PERIOD = 1.0 / RATE
WATCHDOG = 2 * PERIOD          # the default: two sample periods
# A constant test torque spins the simulated arm (0.05 N m reaches the default 3 rad soft
# limit in about 3 s, after which the latched fault zeroes the output): where the soft limit
# is not the subject, the tests lift it.
FREE_ARM = 'arm_soft_limit:=100.0'
TIMING_MARGIN = 0.005          # s: wake-up jitter and message latency

COMMANDER = '''
import sys, rclpy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from rip_core import transport
from rip_msgs import names, qos
transport.init()
node = rclpy.create_node('commander', namespace=names.NAMESPACE)
pub = node.create_publisher(Float64, names.TORQUE_CMD, qos.CONTROL_PUB_QOS)
torque = Float64(data=float(sys.argv[1]))
node.create_subscription(JointState, names.JOINT_STATES, lambda m: pub.publish(torque),
                         qos.CONTROL_SUB_QOS)
rclpy.spin(node)
'''


def start_driver(tmp_path, *params, backend='sim'):
    args = ['--ros-args', '-p', f'backend:={backend}', '-p', f'sample_rate:={RATE}',
            '-p', f'sim_voltage_log:={tmp_path / "volts"}']
    for p in params:
        args += ['-p', p]
    return NodeProcess.python_module('rip_driver.driver_node', *args, log_dir=tmp_path,
                                     name='driver')


def last_voltage(tmp_path) -> float | None:
    text = (tmp_path / 'volts').read_text() if (tmp_path / 'volts').exists() else ''
    return float(text) if text.strip() else None


class Commander:
    """Answers every joint_states with torque_cmd, like the controller; records the last send."""

    def __init__(self, probe: Probe, torque: float) -> None:
        self.torque = torque
        self.active = True
        self.last_sent_ns = 0
        self._pub = probe.publisher(Float64, names.TORQUE_CMD, qos.CONTROL_PUB_QOS)
        probe.node.create_subscription(JointState, names.JOINT_STATES, self._on_state,
                                       qos.CONTROL_SUB_QOS)

    def _on_state(self, _msg) -> None:
        if self.active:
            self._pub.publish(Float64(data=self.torque))
            self.last_sent_ns = time.time_ns()


@pytest.fixture
def probe():
    p = Probe('driver_test')
    yield p
    p.close()


@pytest.fixture
def driver(tmp_path):
    procs = []

    def start(*params):
        procs.append(start_driver(tmp_path, *params))
        return procs[-1]
    yield start
    for proc in procs:
        proc.stop()


def efforts_after(probe, joint_states, stamp_ns):
    return [(s, e) for _, s, _, e in states(probe.snapshot(joint_states)) if s > stamp_ns]


def wait_for_effort(probe, joint_states, value, count=20, timeout=15.0):
    def steady():
        tail = states(probe.snapshot(joint_states))[-count:]
        return len(tail) == count and all(e == value for _, _, _, e in tail)
    assert wait_until(steady, timeout), f'effort never settled at {value}'


def output_zero_after(probe, joint_states, t_ns):
    """(when the applied torque went to zero [ns], the (stamp, effort) samples after t_ns)."""
    after = efforts_after(probe, joint_states, t_ns)
    zeros = [s for s, e in after if e == 0.0]
    assert zeros, 'the applied torque never went to zero'
    assert all(e == 0.0 for s, e in after if s >= zeros[0]), 'output came back without command'
    return zeros[0] - round(PERIOD * 1e9), after


def test_watchdog_zeroes_when_commands_stop(probe, driver, tmp_path):
    proc = driver(FREE_ARM)
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    commander = Commander(probe, 0.05)
    wait_for_effort(probe, joint_states, 0.05)
    commander.active = False
    last_ns = commander.last_sent_ns
    time.sleep(0.2)
    zero_ns, after = output_zero_after(probe, joint_states, last_ns)
    assert (zero_ns - last_ns) * 1e-9 <= WATCHDOG + PERIOD + TIMING_MARGIN
    # and not before the watchdog time: the last command is applied until it is stale
    assert all(e == 0.05 for s, e in after if s < last_ns + WATCHDOG * 1e9)
    assert last_voltage(tmp_path) == 0.0
    assert proc.proc.poll() is None


def test_watchdog_zeroes_when_the_controller_is_killed(probe, driver, tmp_path):
    driver(FREE_ARM)
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    commander = NodeProcess([sys.executable, '-c', COMMANDER, '0.05'], tmp_path, 'commander')
    try:
        wait_for_effort(probe, joint_states, 0.05)
        kill_ns = time.time_ns()
        commander.send(signal.SIGKILL)
        time.sleep(0.2)
        zero_ns, _ = output_zero_after(probe, joint_states, kill_ns)
        assert (zero_ns - kill_ns) * 1e-9 <= WATCHDOG + PERIOD + TIMING_MARGIN
        assert last_voltage(tmp_path) == 0.0
    finally:
        commander.stop()


def test_the_output_guard_zeroes_the_card_when_the_driver_is_killed(probe, driver, tmp_path):
    """SIGKILL of the driver while it holds a voltage: the card's output register (the sim
    voltage log, which outlives the driver) is at 0 V soon after, and the guard said so."""
    proc = driver(FREE_ARM)
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    Commander(probe, 0.05)
    wait_for_effort(probe, joint_states, 0.05)
    assert last_voltage(tmp_path) > 0.1
    proc.send(signal.SIGKILL)
    killed = time.monotonic()
    assert wait_until(lambda: last_voltage(tmp_path) == 0.0, 5.0, interval=0.005)
    took = time.monotonic() - killed
    print(f'0 V {took * 1e3:.0f} ms after the SIGKILL')
    assert wait_until(lambda: 'output guard: the driver (pid' in proc.stderr_path.read_text(), 2.0)
    assert took < 2.0
    assert proc.proc.wait(5.0) == -signal.SIGKILL


def call(probe, future_factory, timeout=5.0, attempts=2):
    """Call a service (the calls here are idempotent); ask again once when no answer came:
    Fast DDS drops a response sent before the client's response reader has matched
    ('failed to send response (timeout)' in the server's log), a discovery race of the
    middleware, not of the driver."""
    for _ in range(attempts):
        future = future_factory()
        if wait_until(future.done, timeout):
            return future.result()
    raise AssertionError(f'no answer from the driver in {attempts} calls')


def test_arm_soft_limit_latches_until_reset(probe, driver, tmp_path):
    driver('arm_soft_limit:=0.2')
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    faults = probe.subscribe(String, names.DRIVER_FAULT, qos.LATCHED_QOS)
    reset = probe.node.create_client(Trigger, names.DRIVER_RESET)
    params = AsyncParameterClient(probe.node, f'{names.NAMESPACE}/{names.DRIVER_NODE}')
    assert params.wait_for_services(10.0) and reset.wait_for_service(10.0)
    Commander(probe, 0.15)                # drives the arm positive, past 0.2 rad in ~0.3 s

    def tripped():
        return any('arm soft limit' in m.data for _, m in probe.snapshot(faults))
    assert wait_until(tripped, 10.0)
    trip = [t for t, m in probe.snapshot(faults) if 'arm soft limit' in m.data][0]
    time.sleep(0.3)                       # the commands keep coming; the output stays at 0
    latched = [(x, e) for t, _, x, e in states(probe.snapshot(joint_states)) if t > trip + 0.05]
    assert len(latched) > 20 and all(e == 0.0 for _, e in latched)
    assert latched[0][0][0] > 0.2
    assert last_voltage(tmp_path) == 0.0

    answer = call(probe, lambda: reset.call_async(Trigger.Request()))
    assert not answer.success and 'still beyond' in answer.message
    result = call(probe, lambda: params.set_parameters([Parameter('arm_soft_limit', value=5.0)]))
    assert result.results[0].successful
    time.sleep(0.1)
    assert all(e == 0.0 for _, _, _, e in states(probe.snapshot(joint_states))[-5:])  # latched

    answer = call(probe, lambda: reset.call_async(Trigger.Request()))
    assert answer.success and 'cleared' in answer.message
    wait_for_effort(probe, joint_states, 0.15, count=5, timeout=2.0)
    assert wait_until(lambda: probe.snapshot(faults)[-1][1].data == '', 2.0)


@pytest.mark.parametrize('how', ['SIGINT', 'SIGTERM', 'exception'])
def test_zero_volts_on_every_exit_path(probe, driver, tmp_path, how):
    proc = driver(FREE_ARM)
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    Commander(probe, 0.02)
    wait_for_effort(probe, joint_states, 0.02)
    assert last_voltage(tmp_path) > 0.15      # the motor is driven: 0.02 N m ~ 0.2 V
    if how == 'exception':
        params = AsyncParameterClient(probe.node, f'{names.NAMESPACE}/{names.DRIVER_NODE}')
        assert params.wait_for_services(10.0)
        params.set_parameters([Parameter('sim_raise_in_cycle', value=True)])
    else:
        proc.send(getattr(signal, how))
    code = proc.wait(10.0)     # a bound for a loaded machine, not a figure
    assert last_voltage(tmp_path) == 0.0
    assert 'Traceback' not in proc.stderr
    assert 'timing:' in proc.stderr
    if how == 'exception':
        assert code == 1
        assert 'stopped, output at 0 V: simulated DAQ fault inside the cycle' in proc.stderr
    else:
        assert code == 0


def test_bad_parameters_are_rejected_with_a_reason(probe, driver):
    driver(FREE_ARM)
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    params = AsyncParameterClient(probe.node, f'{names.NAMESPACE}/{names.DRIVER_NODE}')
    assert params.wait_for_services(10.0)
    rejected = [
        (Parameter('sample_rate', value=500.0), 'read-only'),
        (Parameter('backend', value='nidaqmx'), 'read-only'),
        (Parameter('watchdog_timeout', value=0.2), 'watchdog_timeout'),
        (Parameter('watchdog_timeout', value=0.005), 'shorter than one sample period'),
        (Parameter('voltage_limit', value=0.0), 'voltage_limit must be a finite number > 0'),
        (Parameter('torque_limit', value=math.nan), 'torque_limit'),
        (Parameter('torque_limit', value='high'), 'type'),
    ]
    for param, reason in rejected:
        result = call(probe, lambda: params.set_parameters([param])).results[0]
        assert not result.successful, param.name
        assert reason in result.reason, (param.name, result.reason)
    values = call(probe, lambda: params.get_parameters(
        ['sample_rate', 'watchdog_timeout', 'voltage_limit', 'torque_limit'])).values
    assert [v.double_value for v in values] == [RATE, WATCHDOG, 10.0, 1.0]
    assert all(v.type == ParameterType.PARAMETER_DOUBLE for v in values)

    # a good value is taken and applied at once
    Commander(probe, 0.5)
    wait_for_effort(probe, joint_states, 0.5, count=5)
    assert call(probe, lambda: params.set_parameters(
        [Parameter('torque_limit', value=0.3)])).results[0].successful
    wait_for_effort(probe, joint_states, 0.3, count=5, timeout=2.0)


def test_display_copy_is_the_first_sample_of_each_period_and_follows_its_parameter(probe,
                                                                                   driver):
    """The live view's copy of joint_states (rip_core.display): at 20 Hz one sample per 50 ms
    of stamps (the rig's clock, with its jitter), each the same sample as on joint_states and
    the first of its period; set to 0 live, no more copies."""
    period = 50_000_000
    driver('display_copy_rate:=20.0')
    joint_states = probe.subscribe(JointState, names.JOINT_STATES, DEEP)
    copies = probe.subscribe(JointState, names.DISPLAY_JOINT_STATES, DEEP)
    assert wait_until(lambda: len(probe.snapshot(copies)) >= 40, 20.0)
    samples = {s: (x, e) for _, s, x, e in states(probe.snapshot(joint_states))}
    stamps = sorted(samples)
    copied = [c for c in states(probe.snapshot(copies)) if c[1] > stamps[0]]
    for _, stamp, x, effort in copied:
        assert samples[stamp] == (x, effort)   # the very sample
        before = stamps[stamps.index(stamp) - 1]
        assert before // period < stamp // period   # the first of its period
    periods = [s // period for _, s, _, _ in copied]
    assert len(set(periods)) == len(periods) and periods == sorted(periods)
    params = AsyncParameterClient(probe.node, f'{names.NAMESPACE}/{names.DRIVER_NODE}')
    assert params.wait_for_services(10.0)
    assert call(probe, lambda: params.set_parameters(
        [Parameter('display_copy_rate', value=0.0)])).results[0].successful
    time.sleep(0.3)
    n = len(probe.snapshot(copies))
    time.sleep(1.0)
    assert len(probe.snapshot(copies)) == n


@pytest.mark.parametrize('timing', ['hardware', 'software'])
def test_timing_is_published_and_summarised(probe, driver, timing):
    proc = driver(f'timing:={timing}')
    status = probe.subscribe(String, names.DRIVER_TIMING, qos.LATCHED_QOS)
    assert wait_until(lambda: probe.snapshot(status), 15.0)
    # the sim backend emulates the card's clock: the same loop as on the rig
    assert re.fullmatch(rf'{timing} timing: \d+ cycles at 100 Hz, \d+ late \(\d+ held the '
                        r'output\), \d+ missed, \d+ stale commands not written, \d+ written late',
                        probe.snapshot(status)[-1][1].data)
    assert wait_until(lambda: f'Hz, {timing} timing' in proc.stderr, 5.0)   # the start line
    proc.send(signal.SIGINT)
    assert proc.wait(10.0) == 0
    assert f'timing: {timing} timing: ' in proc.stderr     # the summary at exit


def test_bad_timing_is_refused_with_one_line(tmp_path):
    proc = start_driver(tmp_path, 'timing:=wallclock')
    try:
        assert proc.wait(10.0) == 2
    finally:
        proc.stop()
    assert proc.stderr_path.read_text().strip() == (
        "driver: configuration refused: timing must be one of hardware, auto, software, got 'wallclock'")


def test_missing_ni_driver_exits_with_one_line(tmp_path):
    proc = NodeProcess.python_module('rip_driver.driver_node', log_dir=tmp_path, name='driver')
    try:
        code = proc.wait(30.0)     # a bound for a loaded machine, not a figure
    finally:
        proc.stop()
    stderr = proc.stderr_path.read_text()
    assert code == 2
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    assert lines[0].startswith('driver: configuration refused: NI-DAQmx driver not found')
    assert 'backend:=sim' in lines[0]
    assert 'Traceback' not in stderr
