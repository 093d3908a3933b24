# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The identification experiment node: drives the plant or the rig in place of the controller.

Node `experiment` in /rip (executable `ident_experiment`, or `python -m
rip_ident.experiment_node`); `rip launch sim|rig --experiment ident` starts it with the plant
or the driver (and the recorder with --record).

  subscribes joint_states  one experiment step per new sample (stamp newer than the last; a
                           lock-step resend of the same sample gets the same answer again)
  publishes  torque_cmd    the experiment's arm torque [N m] (rip_ident.experiment)
             ident/phase   std_msgs/String, latched with history: '<phase> <stamp ns>' at
                           each phase change, the stamp of the sample where it begins

When the experiment is done (arm back at rest), the node publishes zero torque and exits with
code 0, which ends the launched set. On every other exit path (Ctrl-C, SIGTERM, an error) it
publishes zero torque in finish(); the plant's and the driver's command watchdogs zero
the torque anyway when the commands stop. Parameters: the fields of ExperimentConfig
(read-only, units in the descriptions).
"""

from __future__ import annotations

from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

from rip_core.params import declare, names_of, specs
from rip_core.runtime import spin_node
from rip_core.scheduling import LoopScheduling, LoopStage
from rip_ident.bagio import format_phase
from rip_ident.errors import IdentError
from rip_ident.experiment import ExperimentConfig, IdentExperiment
from rip_msgs import names
from rip_msgs.convert import joint_state_to_tuple, make_float, make_string
from rip_msgs.qos import CONTROL_PUB_QOS, CONTROL_SUB_QOS, EVENTS_LATCHED_QOS

SPECS = {**specs(ExperimentConfig), **specs(LoopScheduling)}


class ExperimentNode(Node):
    def __init__(self) -> None:
        super().__init__(names.IDENT_EXPERIMENT_NODE, namespace=names.NAMESPACE)
        p = declare(self, SPECS)
        self.experiment = IdentExperiment(
            ExperimentConfig(**{k: p[k] for k in names_of(ExperimentConfig)}))
        self.done = Future()
        self._origin: int | None = None
        self._last_stamp: int | None = None
        self._last_command = 0.0
        self._published_events = 0
        self._command = self.create_publisher(Float64, names.TORQUE_CMD, CONTROL_PUB_QOS)
        self._phase = self.create_publisher(String, names.IDENT_PHASE, EVENTS_LATCHED_QOS)
        self.create_subscription(JointState, names.JOINT_STATES, self._on_sample,
                                 CONTROL_SUB_QOS)
        self.get_logger().info(
            f'identification experiment, at most {self.experiment.config.nominal_duration:.0f} s; '
            f'|u| <= {self.experiment.config.torque_limit:g} N m, arm within '
            f'{self.experiment.config.arm_limit:g} rad of its start')

    def _on_sample(self, msg: JointState) -> None:
        stamp, state, _ = joint_state_to_tuple(msg)
        if self._last_stamp is not None and stamp <= self._last_stamp:
            if stamp == self._last_stamp:
                self._command.publish(make_float(self._last_command))
            return
        self._last_stamp = stamp
        if self._origin is None:
            self._origin = stamp
        u = self.experiment.step((stamp - self._origin) * 1e-9, state)
        self._publish_events()
        self._last_command = 0.0 if self.experiment.done else u
        self._command.publish(make_float(self._last_command))
        if self.experiment.done and not self.done.done():
            if self.experiment.aborted:
                self.get_logger().warning(f'experiment stopped early: {self.experiment.aborted}')
            self.get_logger().info('experiment done: zero torque, arm at rest')
            self.done.set_result(True)

    def _publish_events(self) -> None:
        events = self.experiment.events
        while self._published_events < len(events):
            name, t = events[self._published_events]
            stamp = self._origin + int(round(t * 1e9))
            self._phase.publish(make_string(format_phase(name, stamp)))
            self.get_logger().info(f'phase {name} at t = {t:.2f} s')
            self._published_events += 1

    def finish(self) -> None:
        """Publish zero torque (rip_core.runtime calls it before destroy_node)."""
        self._command.publish(make_float(0.0))


STAGE = LoopStage.ANSWER   # its place in the loop: rip_core.scheduling.LoopStage


def main() -> int:
    return spin_node(names.IDENT_EXPERIMENT_NODE, ExperimentNode, (IdentError,),
                     stage=STAGE)


if __name__ == '__main__':
    raise SystemExit(main())
