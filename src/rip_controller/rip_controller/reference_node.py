# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The reference node: the arm trajectory q_d, q_d', q_d'' for the controller.

Node `reference` in /rip (executable `reference`, or `python -m rip_controller.reference_node`).

  publishes  reference  trajectory_msgs/JointTrajectoryPoint: positions [q_d] rad,
                        velocities [q_d'] rad/s, accelerations [q_d''] rad/s^2,
                        time_from_start = the time t the point is for

Time base t [s]:
  real time   a steady timer at `rate` (REAL_TIME_RATE, below the loop's: the controller
              carries the latest point forward to each sample); t counts from the node's
              start.
  sim time    (use_sim_time:=true, lock-step) points for the /clock times themselves
              (t = simulated time, 0 at the plant's start), so the controller can pair each
              joint_states sample with the reference of the same instant - the timing of
              the headless loop, where the controller uses q_d(t_k) at tick k. On /clock
              t_k the node publishes q_d(t_{k+1}) (the step learnt from the last two ticks),
              so the point is at the controller before sample k+1 and the reference is off
              the lock-step loop's critical path; q_d(t_k) itself goes out first whenever it
              has not been published yet (the first ticks).

Parameters: the fields of ReferenceParams are live. The on-set callback refuses a set that
ReferenceParams refuses (TrajectoryError), with that reason, and the old trajectory stays;
the post-set callback hands the accepted values to ReferenceGenerator.update at the current
t, which blends from the old trajectory to the new one over blend_time without a jump in q_d.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from trajectory_msgs.msg import JointTrajectoryPoint

from rip_controller.errors import RipControllerError, TrajectoryError
from rip_controller.reference import ReferenceGenerator, ReferenceParams
from rip_core.params import accept, declare, names_of, param, reject, specs, values
from rip_core.runtime import spin_node
from rip_core.scheduling import LoopScheduling, LoopStage
from rip_msgs import names
from rip_msgs.cdr import pack_reference
from rip_msgs.convert import time_to_ns
from rip_msgs.qos import CONTROL_PUB_QOS, PAIRED_SUB_QOS

# Real time: points per second. The controller carries the latest point forward to each of
# its samples along the point's own derivatives (rip_controller.carry.carry_reference), which is
# exact to third order: over 10 ms the default sine is off by A w^3 dt^3 / 6 = 8e-8 rad, the
# default step edge by 8e-6 rad - at a tenth of the publishing cost of one point per 1 kHz
# sample (docs/results/1khz-loop.md).
REAL_TIME_RATE = 100.0


@dataclass(frozen=True)
class ReferenceNodeParams:
    """The reference node's parameter beside the trajectory's (ReferenceParams)."""

    rate: float = param(REAL_TIME_RATE, 'publishing rate in real time (the controller carries '
                        'each point forward to its samples); under sim time one point per '
                        '/clock message', 'Hz', 1.0, 100000.0, read_only=True)


SPECS = {**specs(ReferenceParams), **specs(ReferenceNodeParams), **specs(LoopScheduling)}
_TRAJECTORY = names_of(ReferenceParams)


class ReferenceNode(Node):
    def __init__(self) -> None:
        super().__init__(names.REFERENCE_NODE, namespace=names.NAMESPACE)
        p = declare(self, SPECS)
        self.generator = ReferenceGenerator(ReferenceParams(**{k: p[k] for k in _TRAJECTORY}))
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        self._pub = self.create_publisher(JointTrajectoryPoint, names.REFERENCE, CONTROL_PUB_QOS)
        self._t = 0.0
        self._clock_ns: int | None = None      # sim time: the last /clock
        self._step_ns = 0                      # sim time: its step
        self._published_ns: int | None = None  # sim time: the latest point published
        if self.sim_time:
            self.create_subscription(ClockMsg, names.CLOCK, self._on_clock, PAIRED_SUB_QOS)
        else:
            self._origin = time.monotonic()
            self.create_timer(1.0 / p['rate'], self._on_timer,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f'{self.generator.params.type} reference, '
            + ('one point per /clock tick' if self.sim_time else f'{p["rate"]:g} Hz'))

    def _publish(self, t: float) -> None:
        self._t = t
        self._pub.publish(pack_reference(t, *self.generator.sample(t)))

    def _on_clock(self, msg: ClockMsg) -> None:
        now = time_to_ns(msg.clock)
        # the lock-step plant resends /clock with an unanswered sample: the point for it may
        # have gone out before the controller's subscription matched, so it goes out again
        resent = now == self._clock_ns
        if self._clock_ns is not None and now > self._clock_ns:
            self._step_ns = now - self._clock_ns
        self._clock_ns = now
        for ns in (now, now + self._step_ns):
            if resent or self._published_ns is None or ns > self._published_ns:
                self._published_ns = max(ns, self._published_ns or ns)
                self._publish(ns / 1e9)

    def _on_timer(self) -> None:
        self._publish(time.monotonic() - self._origin)

    def _validate_parameters(self, parameters):
        try:
            ReferenceParams(**{**values(self.get_parameters(_TRAJECTORY)), **values(parameters)})
        except TrajectoryError as exc:
            return reject(exc)
        return accept()

    def _apply_parameters(self, parameters) -> None:
        if any(p.name in _TRAJECTORY for p in parameters):
            new = self.generator.update(self._t, **values(self.get_parameters(_TRAJECTORY)))
            self.get_logger().info(f'reference now {new} (blending from t = {self._t:.3f} s)')


# what `rip launch sim --compose` (rip_bringup.compose) builds in its one process
NODE, NAME, CONFIG_ERRORS = ReferenceNode, names.REFERENCE_NODE, (RipControllerError,)
STAGE = LoopStage.FEED   # its place in the loop: rip_core.scheduling.LoopStage


def main() -> int:
    return spin_node(names.REFERENCE_NODE, NODE, CONFIG_ERRORS, stage=STAGE)


if __name__ == '__main__':
    raise SystemExit(main())
