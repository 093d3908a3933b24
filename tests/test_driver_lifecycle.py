# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""The driver as a managed (lifecycle) node, in its own process on the sim backend.

Walked through with the lifecycle's own services, as `ros2 lifecycle set` does: nothing is
published unconfigured; configure publishes the encoders with no torque while commands
arrive; activate lets them through; deactivate brakes the arm (torque against its motion)
and then holds zero; cleanup stops the cycle, a second configure starts it again; shutdown
ends the process with 0 V on the card. A configure that fails (no NI-DAQmx driver) goes
through ErrorProcessing, says why, and leaves the node unconfigured and alive.
"""

import signal

import pytest
from graph_helpers import states
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from node_processes import NodeProcess, Probe, wait_until
from sensor_msgs.msg import JointState
from test_driver_node import FREE_ARM, Commander, call, last_voltage, start_driver

from rip_msgs import names, qos

TORQUE = 0.05   # N m: spins the free arm up within a second or two


@pytest.fixture
def probe():
    p = Probe('lifecycle_test')
    yield p
    p.close()


class Lifecycle:
    """The driver's lifecycle services, as `ros2 lifecycle` calls them."""

    def __init__(self, probe: Probe) -> None:
        self.probe = probe
        node = f'{names.NAMESPACE}/{names.DRIVER_NODE}'
        with probe._lock:
            self.change = probe.node.create_client(ChangeState, f'{node}/change_state')
            self.get = probe.node.create_client(GetState, f'{node}/get_state')
        assert self.change.wait_for_service(timeout_sec=30.0), 'no lifecycle services'

    def state(self) -> str:
        answer = call(self.probe, lambda: self.get.call_async(GetState.Request()))
        return answer.current_state.label

    def set(self, transition: int, timeout: float = 10.0) -> bool:
        request = ChangeState.Request(transition=Transition(id=transition))
        future = self.change.call_async(request)   # a transition is not repeated on no answer
        assert wait_until(future.done, timeout), f'no answer to transition {transition}'
        return future.result().success


def samples(probe, joint_states, after_ns=0):
    return [(s, q, e) for _, s, q, e in states(probe.snapshot(joint_states)) if s > after_ns]


def test_the_lifecycle_gates_the_torque_and_brakes_on_deactivate(probe, tmp_path):
    proc = start_driver(tmp_path, FREE_ARM, 'autostart:=false')
    try:
        joint_states = probe.subscribe(JointState, names.JOINT_STATES, qos.CONTROL_SUB_QOS)
        Commander(probe, TORQUE)
        life = Lifecycle(probe)
        assert life.state() == 'unconfigured'
        assert not probe.snapshot(joint_states)

        assert life.set(Transition.TRANSITION_CONFIGURE) and life.state() == 'inactive'
        assert wait_until(lambda: len(samples(probe, joint_states)) > 50, 20)
        assert all(e == 0.0 for _, _, e in samples(probe, joint_states)), 'torque while inactive'

        assert life.set(Transition.TRANSITION_ACTIVATE) and life.state() == 'active'
        assert wait_until(lambda: any(abs(q[2]) > 1.0 for _, q, _ in samples(
            probe, joint_states)), 20), 'the command did not spin the arm'
        assert samples(probe, joint_states)[-1][2] == pytest.approx(TORQUE)

        before = samples(probe, joint_states)[-1][0]
        assert life.set(Transition.TRANSITION_DEACTIVATE) and life.state() == 'inactive'
        done = samples(probe, joint_states)[-1][0]
        braking = [(q, e) for s, q, e in samples(probe, joint_states, before) if s <= done]
        assert any(e * q[2] < 0.0 for q, e in braking), 'no torque against the arm\'s motion'
        assert wait_until(lambda: len(samples(probe, joint_states, done)) > 30, 10)
        after = samples(probe, joint_states, done)
        assert all(e == 0.0 for _, _, e in after), 'torque after deactivate'
        assert abs(after[0][1][2]) < max(abs(q[2]) for q, _ in braking) / 2

        assert life.set(Transition.TRANSITION_CLEANUP) and life.state() == 'unconfigured'
        assert last_voltage(tmp_path) == 0.0
        stopped = len(probe.snapshot(joint_states))
        assert not wait_until(lambda: len(probe.snapshot(joint_states)) > stopped + 5, 1.0)

        assert life.set(Transition.TRANSITION_CONFIGURE) and life.state() == 'inactive'
        assert wait_until(lambda: len(probe.snapshot(joint_states)) > stopped + 20, 20)

        assert life.set(Transition.TRANSITION_INACTIVE_SHUTDOWN)
        assert proc.wait(20.0) == 0
        assert last_voltage(tmp_path) == 0.0
    finally:
        proc.stop()


def test_a_failed_configure_goes_through_error_processing_and_stays_alive(probe, tmp_path):
    proc = NodeProcess.python_module('rip_driver.driver_node', '--ros-args', '-p',
                                     'autostart:=false', log_dir=tmp_path, name='driver')
    try:
        life = Lifecycle(probe)
        assert life.set(Transition.TRANSITION_CONFIGURE) is False
        assert life.state() == 'unconfigured'
        assert wait_until(lambda: 'NI-DAQmx driver not found' in proc.stderr_path.read_text(), 10)
        assert 'backend:=sim' in proc.stderr_path.read_text()
        assert proc.proc.poll() is None
        proc.send(signal.SIGINT)
        assert proc.wait(20.0) == 0
    finally:
        proc.stop()
    assert 'Traceback' not in proc.stderr_path.read_text()
