# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
`rip launch rig` walks the managed driver through its lifecycle, as a ROS lifecycle manager.

The driver starts unconfigured (autostart false); once its lifecycle services answer, the
launch asks for configure (the card opens, the encoders are read, 0 V) and says what the
encoders read, then for activate (torque_cmd drives the motor). When the set stops, the
launch asks for deactivate first, so the driver brakes the arm to rest before every node
gets SIGINT. The calls go through a private rclpy context in a thread of their own, so the
launch keeps watching its processes meanwhile; a transition that fails is the driver's
reason (in its own log, ErrorProcessing) and stops the set.
"""

from __future__ import annotations

import threading
import time

from rip_msgs import names

SERVICE_WAIT_S = 120.0   # the driver's process start, a first numba compile included [s]
TRANSITION_WAIT_S = 30.0   # one transition (deactivate brakes for up to brake_timeout) [s]


class LifecycleWalk:
    """Configure, then activate, a managed node in a thread; deactivate it on request."""

    def __init__(self, node: str, say) -> None:
        self.node = f'{names.NAMESPACE}/{node}'
        self.say = say
        self.failure: str | None = None   # why the walk stopped the set
        self.active = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name='lifecycle-walk', daemon=True)
        self._context = self._node = self._change = self._executor = None

    def start(self) -> None:
        self._thread.start()

    def _run(self) -> None:
        import rclpy
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        from sensor_msgs.msg import JointState

        from rip_core import transport
        from rip_msgs import qos
        self._context = rclpy.Context()
        transport.init(context=self._context, signal_handler_options=SignalHandlerOptions.NO)
        self._node = rclpy.create_node(f'rip_launch_lifecycle_{id(self)}', context=self._context,
                                       namespace=names.NAMESPACE,
                                       start_parameter_services=False, enable_rosout=False)
        self._change = self._node.create_client(ChangeState, f'{self.node}/change_state')
        latest: list = []

        def keep(msg) -> None:
            latest[:] = [msg]
        self._node.create_subscription(JointState, names.JOINT_STATES, keep, qos.CONTROL_SUB_QOS)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self._node)
        deadline = time.monotonic() + SERVICE_WAIT_S
        while not self._change.wait_for_service(timeout_sec=0.2):
            if self._stop.is_set():
                return
            if time.monotonic() > deadline:
                self.failure = f'{self.node} offered no lifecycle services in {SERVICE_WAIT_S:g} s'
                return
        if not self._transition(Transition.TRANSITION_CONFIGURE, 'configure'):
            return
        deadline = time.monotonic() + 5.0
        while not latest and time.monotonic() < deadline and not self._stop.is_set():
            self._executor.spin_once(timeout_sec=0.05)
        if latest:
            q1, q2 = latest[-1].position[:2]
            self.say(f'{self.node} configured: arm q1 = {q1:+.3f} rad, pendulum q2 = '
                     f'{q2:+.3f} rad, output 0 V; activating')
        if not self._stop.is_set() and self._transition(Transition.TRANSITION_ACTIVATE,
                                                        'activate'):
            self.active.set()
            self.say(f'{self.node} active: torque_cmd drives the motor')

    def _transition(self, transition: int, label: str) -> bool:
        """Ask for `transition`; False (with self.failure) when refused or unanswered."""
        from lifecycle_msgs.msg import Transition
        from lifecycle_msgs.srv import ChangeState
        future = self._change.call_async(ChangeState.Request(
            transition=Transition(id=transition)))
        self._executor.spin_until_future_complete(future, timeout_sec=TRANSITION_WAIT_S)
        if not future.done():
            self.failure = f'{self.node} did not answer {label} in {TRANSITION_WAIT_S:g} s'
        elif not future.result().success:
            self.failure = f'{self.node} refused {label} (its reason above)'
        return self.failure is None

    def stop(self, deactivate: bool) -> None:
        """End the walk; with `deactivate`, an active node first brakes the arm to rest."""
        self._stop.set()
        self._thread.join(TRANSITION_WAIT_S)
        if deactivate and self.active.is_set():
            from lifecycle_msgs.msg import Transition
            self.say(f'{self.node}: deactivating (the arm brakes to rest)')
            if self._transition(Transition.TRANSITION_DEACTIVATE, 'deactivate'):
                self.say(f'{self.node} inactive: output 0 V')
            else:
                self.say(self.failure)
        self.active.clear()
        if self._node is not None:
            import rclpy
            self._executor.shutdown()
            self._node.destroy_node()
            rclpy.try_shutdown(context=self._context)
