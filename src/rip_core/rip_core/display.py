# SPDX-FileCopyrightText: 2026 RIP stack maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The display copies: one message per display period, for viewers.

The plant (rip_sim.plant_node), the driver (rip_driver.driver_node) and the bag player
(rip_bag.player) publish every joint_states sample at the loop's rate for the controller and,
besides, a copy of the first sample of each display period on names.DISPLAY_JOINT_STATES:
the same bytes (or message), nothing recomputed. The live view (rip_live.live_node) reads
that instead of joint_states. Why: DDS delivers every sample of a topic to every reader's
process, taken or not, and each reader of joint_states is one more that the loop's writer
serves inside its publish, on the sample's way to the controller. The copy costs the writer
one more publish per display period, after the sample has gone out and with no reader of
the loop topic added; a DDS content filter on joint_states would have cost an evaluation
per sample inside the loop's publish (Fast DDS evaluates filters in the writer).

The controller (rip_controller.controller_node) does the same for its diagnostics: besides
the seven controller/<d> topics at diagnostics_rate, one message per display period on
names.DISPLAY_DIAGNOSTICS with all seven of the first control step of the period
(rip_msgs.cdr.DISPLAY_DIAGNOSTICS: a std_msgs/Float64MultiArray labelled with the fields),
published after the step's torque; the live view reads that one topic instead of the seven,
so the controller's thread has no reader more on those for the view, and the view's
process is handed 60 messages a second instead of 700. The bag player makes it from the
recorded diagnostics.

The topics are hidden (a name token starting with '_'): a recorder of every topic leaves
them out (they hold nothing the recorded topics do not), `ros2 topic list` shows them with
--include-hidden-topics. Publisher QoS DISPLAY_PUB_QOS (reliable, newest only).

Decimation on the sample stamps (DisplayDecimator, no rclpy): a sample is copied when its
stamp lies in another display period (stamp // period) than the last one copied. So `rate`
copies per second of sample time on average at any sample rate, the first sample of each
period, whatever the jitter or skipped ticks; a sample published again with the same stamp
(the lock-step resend) is not copied again, and a recording played again from its start
(stamps going back) is copied from its first sample. A rate <= 0 copies nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

from sensor_msgs.msg import JointState

from rip_core.params import param, specs
from rip_msgs import names
from rip_msgs.qos import DISPLAY_PUB_QOS


@dataclass(frozen=True)
class DisplayCopyParams:
    """The display copy's parameter, of the plant, the driver and the controller alike."""

    display_copy_rate: float = param(
        60.0, 'rate of the display copy for the live view, one per period of sample time '
        f'(plant, driver: {names.DISPLAY_JOINT_STATES}; controller: '
        f'{names.DISPLAY_DIAGNOSTICS}); 0 = none', 'Hz', 0.0, 1000.0)


PARAMETER = 'display_copy_rate'
DISPLAY_COPY_RATE = specs(DisplayCopyParams)[PARAMETER]


class DisplayDecimator:
    """Which samples start a display period of 1 / rate_hz, by their stamps."""

    def __init__(self, rate_hz: float) -> None:
        self.set_rate(rate_hz)

    def set_rate(self, rate_hz: float) -> None:
        """Take a new rate [Hz]: the next sample is copied, then one per period stamp // period."""
        # (capped: a rate too small for a float period copies the first sample only)
        self.period_ns = round(min(1e9 / rate_hz, 2.0 ** 62)) if rate_hz > 0 else 0
        self._last: int | None = None   # the display period of the last copy

    def due(self, stamp_ns: int) -> bool:
        """Return whether the sample stamped stamp_ns [ns] is copied (and count it so)."""
        period = self.period_ns
        if period <= 0:
            return False
        index = stamp_ns // period
        if index == self._last:
            return False
        self._last = index
        return True


class DisplayCopy:
    """A display copy's publisher on a node, following its display_copy_rate parameter."""

    def __init__(self, node, rate_hz: float, msg_type=JointState,
                 topic: str = names.DISPLAY_JOINT_STATES) -> None:
        self.decimator = DisplayDecimator(rate_hz)
        self.publisher = node.create_publisher(msg_type, topic, DISPLAY_PUB_QOS)
        # after a successful set: the descriptor's range has been checked by then
        node.add_post_set_parameters_callback(self._on_set)

    def due(self, stamp_ns: int) -> bool:
        """Return whether the message of the sample stamped stamp_ns [ns] is to be published."""
        return self.decimator.due(stamp_ns)

    def publish(self, message) -> None:
        """Publish the copy (bytes or a message of the topic's type)."""
        self.publisher.publish(message)

    def offer(self, stamp_ns: int, message) -> None:
        """Publish `message` (bytes or a message) when the sample stamped stamp_ns is due."""
        if self.decimator.due(stamp_ns):
            self.publisher.publish(message)

    def _on_set(self, parameters) -> None:
        for p in parameters:
            if p.name == PARAMETER:
                self.decimator.set_rate(p.value)
